#!/usr/bin/python3
"""The Python participant as a package: pip-installed into a venv, then used by a coupled run.

A venv made with --system-site-packages (Debian's pyzmq and setuptools are used as they are,
nothing is downloaded) gets `pip install --no-deps --no-build-isolation` of a copy of
interfaces/python; then
  - `import partita_participant` there comes from the venv, with the C++ project's version;
  - a copy of solid/tube/python/tube_law_solid.py outside the source tree (so its fallback to
    the tree's module cannot apply) is the solid of a short elastic-tube run under `fsi run`,
    started with the venv's python; the run completes.
Exit status 77 (skipped) when python3-venv, setuptools or pyzmq is missing, 1 on a failure.

    test_python_package.py SOURCE_DIR FSI VERSION
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

SKIP = 77


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, **kw)


def fail(what, proc=None):
    print("FAIL: " + what)
    if proc is not None:
        print(proc.stdout + proc.stderr)
    sys.exit(1)


def main():
    src, fsi, version = sys.argv[1:4]
    try:
        import zmq  # noqa: F401
    except ImportError:
        print("SKIP: %s cannot import zmq (Debian package python3-zmq)" % sys.executable)
        return SKIP
    try:
        import setuptools  # noqa: F401  (the build backend, used without build isolation)
    except ImportError:
        print("SKIP: %s cannot import setuptools (Debian package python3-setuptools)"
              % sys.executable)
        return SKIP
    work = tempfile.mkdtemp(prefix="partita-pip-")
    try:
        venv = os.path.join(work, "venv")
        p = run([sys.executable, "-m", "venv", "--system-site-packages", venv])
        if p.returncode != 0:
            print("SKIP: `python3 -m venv` failed (Debian package python3-venv):\n" + p.stderr)
            return SKIP
        python = os.path.join(venv, "bin", "python")
        package = shutil.copytree(os.path.join(src, "interfaces", "python"),
                                  os.path.join(work, "package"),
                                  ignore=shutil.ignore_patterns("build", "*.egg-info",
                                                                "__pycache__"))
        env = dict(os.environ, PIP_DISABLE_PIP_VERSION_CHECK="1", PIP_NO_INPUT="1")
        p = run([python, "-m", "pip", "install", "--no-deps", "--no-build-isolation",
                 "--no-index", package], env=env)
        if p.returncode != 0:
            fail("pip install of interfaces/python", p)

        p = run([python, "-c", "import partita_participant as m; print(m.__file__); "
                 "print(m.__version__)"], cwd=work)
        if p.returncode != 0:
            fail("import partita_participant in the venv", p)
        where, got = p.stdout.split()
        print("imported %s, version %s" % (where, got))
        if not os.path.realpath(where).startswith(os.path.realpath(venv) + os.sep):
            fail("partita_participant came from %s, not from the venv %s" % (where, venv))
        if got != version:
            fail("partita_participant.__version__ is %s; the C++ project is %s" % (got, version))
        p = run([python, "-m", "pip", "show", "partita-participant"], env=env)
        if "Version: %s" % version not in p.stdout:
            fail("pip show partita-participant", p)

        os.mkdir(os.path.join(work, "participant"))
        script = shutil.copy(os.path.join(src, "solid", "tube", "python", "tube_law_solid.py"),
                             os.path.join(work, "participant"))
        run_dir = os.path.join(work, "run")
        p = run([fsi, "run", os.path.join(src, "cases", "elastic_tube_1d"), "--quiet",
                 "--run-dir", run_dir, "--set", "run.end_time=0.05",
                 "--set", 'participants.solid.program="%s"' % python,
                 "--set", 'participants.solid.args=["%s"]' % script])
        if p.returncode != 0:
            log = os.path.join(run_dir, "solid.log")
            fail("fsi run with the venv's participant" +
                 (":\n" + open(log).read() if os.path.exists(log) else ""), p)
        with open(os.path.join(run_dir, "summary.json")) as f:
            summary = json.load(f)
        if summary["status"] != "completed" or summary["windows"] != 5:
            fail("summary.json: %s" % summary)
        print("PASS: the pip-installed participant ran %d windows, %.2f iterations per window"
              % (summary["windows"], summary["mean_iterations"]))
        return 0
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
