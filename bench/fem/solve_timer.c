/* LD_PRELOAD timer for the sparse direct solver calls of partita-solid (bench/fem_scaling.sh).
 * Wraps cholmod_analyze, cholmod_factorize_p, cholmod_solve and the UMFPACK symbolic, numeric
 * and solve calls (the program links SuiteSparse dynamically), adds up their wall time, and at
 * exit writes one line to the file named by PARTITA_SOLVE_TIMER (or stderr):
 *   solve_timer analyze_s factorize_s solve_s calls_factorize
 * Build: cc -O2 -shared -fPIC -o solve_timer.so solve_timer.c -ldl */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double t_analyze, t_factor, t_solve;
static long n_factor;

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

#define WRAP(ret, name, acc, cnt, params, args)                    \
  ret name params {                                                \
    static ret (*real) params;                                     \
    if (!real) real = (ret(*) params)dlsym(RTLD_NEXT, #name);      \
    double t0 = now();                                             \
    ret r = real args;                                             \
    acc += now() - t0;                                             \
    cnt;                                                           \
    return r;                                                      \
  }

WRAP(void*, cholmod_analyze, t_analyze, (void)0, (void* A, void* c), (A, c))
WRAP(int, cholmod_factorize_p, t_factor, ++n_factor,
     (void* A, double* beta, int* fset, size_t fsize, void* L, void* c), (A, beta, fset, fsize, L, c))
WRAP(void*, cholmod_solve, t_solve, (void)0, (int sys, void* L, void* B, void* c), (sys, L, B, c))
WRAP(int, umfpack_di_symbolic, t_analyze, (void)0,
     (int m, int n, const int* Ap, const int* Ai, const double* Ax, void** S, const double* C, double* I),
     (m, n, Ap, Ai, Ax, S, C, I))
WRAP(int, umfpack_di_numeric, t_factor, ++n_factor,
     (const int* Ap, const int* Ai, const double* Ax, void* S, void** N, const double* C, double* I),
     (Ap, Ai, Ax, S, N, C, I))
WRAP(int, umfpack_di_solve, t_solve, (void)0,
     (int sys, const int* Ap, const int* Ai, const double* Ax, double* X, const double* B, void* N,
      const double* C, double* I),
     (sys, Ap, Ai, Ax, X, B, N, C, I))

__attribute__((destructor)) static void report(void) {
  const char* path = getenv("PARTITA_SOLVE_TIMER");
  FILE* f = path && *path ? fopen(path, "w") : stderr;
  if (!f) return;
  fprintf(f, "solve_timer %.6f %.6f %.6f %ld\n", t_analyze, t_factor, t_solve, n_factor);
  if (f != stderr) fclose(f);
}
