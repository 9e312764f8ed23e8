#pragma once
// Transient dynamics  M a + f_int(u) = f_ext  by the generalized-alpha method (J. Chung and
// G. M. Hulbert, J. Appl. Mech. 60 (1993) 371-375, doi:10.1115/1.2900803):
//   M a_{n+1-am} + f_int(u_{n+1-af}) = f_ext,   x_{n+1-a} = (1 - a) x_{n+1} + a x_n,
//   u_{n+1} = u_n + dt v_n + dt^2 ((1/2 - beta) a_n + beta a_{n+1}),
//   v_{n+1} = v_n + dt ((1 - gamma) a_n + gamma a_{n+1}),
// with the spectral radius at infinite frequency rho_inf in [0, 1] (eq. 25 of the paper):
//   am = (2 rho_inf - 1)/(rho_inf + 1), af = rho_inf/(rho_inf + 1),
//   gamma = 1/2 - am + af, beta = (1 - am + af)^2 / 4.
// Second-order accurate, unconditionally stable for linear problems; rho_inf = 1 is the
// trapezoidal rule (no dissipation), rho_inf = 0 annihilates the highest modes in one step.
// Each step solves for u_{n+1} by Newton with the tangent (1-am)/(beta dt^2) M + (1-af) K,
// which keeps K's sparsity pattern, so the symbolic analysis is done once for the run.
//
// Usage: GeneralizedAlpha ga(model, f_ext, options); ga.start(u0, v0);
//        while (ga.time() < t_end) ga.step();   // ga.u(), ga.v(), ga.a()
#include <Eigen/Core>
#include <functional>
#include <memory>

#include "partita/fem/linear_solver.hpp"
#include "partita/fem/model.hpp"
#include "partita/fem/static_solver.hpp"

namespace partita::fem {

// Newton's matrix within a time step: factorized at every iteration (full Newton), or the
// step's first factorization kept while the residual contracts by at least reuse_contraction
// per iteration (modified Newton; only the residual is assembled then), and factorized afresh
// at the current iterate when it does not. The converged answer differs by the Newton
// tolerance only. kept_across_steps also carries the factorization into the following steps
// (the step's first iteration uses it unchecked, the contraction test from the second on), for
// runs whose Newton matrix changes little from step to step (a coupled solid's windows).
enum class NewtonMatrix { every_iteration, kept_while_contracting, kept_across_steps };

struct DynamicOptions {
  double time_step = 0.0;    // s
  double rho_inf = 1.0;      // spectral radius at infinite frequency, [0, 1]
  int max_iterations = 20;   // Newton iterations per step
  double tolerance = 1e-10;  // relative residual
  double displacement_tolerance = 1e-10;
  LinearSolverKind linear_solver = LinearSolverKind::automatic;
  NewtonMatrix newton_matrix = NewtonMatrix::every_iteration;
  double reuse_contraction = 0.1;  // |r_k+1| <= this |r_k| keeps the factorization
};

class GeneralizedAlpha {
 public:
  // f_ext: constant external force (all DOFs); prescribed DOFs stay at model.prescribed().
  GeneralizedAlpha(const Model& model, Eigen::VectorXd f_ext, const DynamicOptions& options);
  ~GeneralizedAlpha();

  // Initial state (all DOFs); the initial acceleration solves M a0 = f_ext - f_int(u0).
  void start(const Eigen::VectorXd& u0, const Eigen::VectorXd& v0);
  // Advances one time step; throws NewtonError with the residual history on failure.
  StepReport step();

  // Coupled runs (partita/fem/participant.hpp): the external force of the following steps (all
  // DOFs), already evaluated at t_{n+1-af}; and the whole state, for implicit-coupling
  // checkpoints. A restored state continues exactly as the saved one did.
  void set_external_force(const Eigen::VectorXd& f_ext) { f_ext_ = model_.restrict_free(f_ext); }
  double alpha_f() const { return af_; }
  // A configuration-dependent external force g(u) (all DOFs, N/m: a follower load such as
  // Model::follower_traction_load) added to f_ext, evaluated at u_{n+1-af} like f_int; dg, when
  // asked for, is dg/du over the free DOFs in the model's tangent pattern. The Newton matrix
  // becomes (1-am)/(beta dt^2) M + (1-af) (K - dg), unsymmetric: LU from then on
  // (linear_solver = "cholmod" is refused). An empty function removes it.
  using FollowerLoad =
      std::function<void(const Eigen::VectorXd& u, Eigen::VectorXd& g, SparseMatrix* dg)>;
  void set_follower_load(FollowerLoad load);
  struct State {
    Eigen::VectorXd u, v, a;  // all DOFs
    double t = 0.0;
    int step = 0;
  };
  State state() const { return {u_, v_, a_, t_, step_}; }
  void restore(const State& s) {
    u_ = s.u;
    v_ = s.v;
    a_ = s.a;
    t_ = s.t;
    step_ = s.step;
  }

  double time() const { return t_; }
  const Eigen::VectorXd& u() const { return u_; }
  const Eigen::VectorXd& v() const { return v_; }
  const Eigen::VectorXd& a() const { return a_; }
  int symbolic_analyses() const;
  int factorizations() const;

 private:
  const Model& model_;
  Eigen::VectorXd f_ext_;  // free DOFs
  DynamicOptions opt_;
  double am_, af_, beta_, gamma_;
  double t_ = 0.0;
  Eigen::VectorXd u_, v_, a_;  // all DOFs
  SparseMatrix M_;             // free DOFs
  // The Newton matrices in the model's pattern (M's), kept from step to step so that their
  // storage is reused and c M + (1-af) K is formed entry by entry in place.
  SparseMatrix K_, G_, S_;
  void factorize_newton_matrix(double c_a);
  bool carried_factorization_ = false;  // kept_across_steps: the solver's factorization is valid
  FollowerLoad follower_;
  std::unique_ptr<SparseDirectSolver> solver_;
  int step_ = 0;
};

}  // namespace partita::fem
