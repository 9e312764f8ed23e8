#!/usr/bin/python3
# The Python tube-law solid (solid/tube/python/tube_law_solid.py) with its restart support
# switched off: a participant whose Hello lacks the CanSaveState capability, for the test that
# the coupler refuses run.checkpoint_interval > 0 with it, by name, before the first window.
import os
import runpy
import sys

here = os.path.dirname(os.path.abspath(__file__))
try:  # the package (pip install ./interfaces/python), else the copy in this source tree
    import partita_participant
except ModuleNotFoundError:
    sys.path.insert(0, os.path.join(here, "..", "..", "interfaces", "python"))
    import partita_participant

partita_participant.Participant.declare_restartable = lambda self: None
runpy.run_path(os.path.join(here, "..", "..", "solid", "tube", "python", "tube_law_solid.py"),
               run_name="__main__")
