/* tests/testutil.h -- shared helpers for the CMocka tests. */
#ifndef VMM_TESTUTIL_H
#define VMM_TESTUTIL_H

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

/* |a - b| <= abs_tol + rel_tol * |b|, in double (assert_float_equal casts to float). */
void vmm_assert_close_(double a, double b, double rel_tol, double abs_tol, const char *expr, const char *file,
                       int line);
#define assert_close(a, b, rel, abs_)                                                                        \
    vmm_assert_close_((double)(a), (double)(b), (rel), (abs_), #a, __FILE__, __LINE__)

/* A tolerance chosen by the real type of the core under test: VMM_TOL(double_tol, float_tol).
 * `make check REAL=float` compiles the tests with -DVMM_REAL_FLOAT (vmm_real = float, eps
 * 1.2e-7); use this where a double tolerance cannot hold in float, e.g.
 *     assert_close(x, ref, VMM_TOL(1e-12, 1e-5), VMM_TOL(1e-14, 1e-6));
 * The double build keeps its tolerance unchanged. VMM_TEST_FLOAT is 1 in the float build. */
#ifdef VMM_REAL_FLOAT
#define VMM_TOL(double_tol, float_tol) (float_tol)
#define VMM_TEST_FLOAT                 1
#else
#define VMM_TOL(double_tol, float_tol) (double_tol)
#define VMM_TEST_FLOAT                 0
#endif

/* VMM_TEST_SAN is 1 in the sanitizer builds (gcc or clang -fsanitize=address: make check's
 * build/asan tree, SAN=1), 0 otherwise. A test that repeats one code path on many inputs to
 * assert a statistic over them may run fewer repetitions there, asserting per repetition what
 * holds per repetition: the sanitizers look for memory errors and undefined behaviour, which
 * the same path shows on the first inputs as on the last; the plain suite asserts the
 * statistic on the full count. Say so at the test. */
#if defined(__SANITIZE_ADDRESS__)
#define VMM_TEST_SAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VMM_TEST_SAN 1
#endif
#endif
#ifndef VMM_TEST_SAN
#define VMM_TEST_SAN 0
#endif

/* Path of the vmm program under test ($VMM, default build/vmm). */
const char *vmm_test_prog(void);
/* Runs a shell command; returns its exit status (-1 if it could not run). Output captured into
 * out[size] (stdout and stderr merged) when out != NULL. */
int vmm_test_run(char *out, size_t size, const char *fmt, ...);
/* Writes text to a file; returns 0 on success. */
int vmm_test_write(const char *path, const char *text);
/* A fresh temporary directory path (created), e.g. /tmp/vmm-test-XXXXXX, in a static buffer (copy it
 * before the next call). It is removed with its contents when the test process exits normally
 * (kept with VMM_TEST_KEEP=1, and after a crash). */
const char *vmm_test_tmpdir(void);
/* Removes dir and everything in it, if it is a directory vmm_test_tmpdir made (/tmp/vmm-test-*). */
void vmm_test_rmtmp(const char *dir);
/* Directory of the vendored KVLCC2 HSVA data (data/kvlcc2/hsva), or NULL when it is missing (the
 * caller fails, saying so). */
const char *vmm_test_kvlcc2_dir(void);

/* A noise-free manoeuvre of model on ship (given thrust): kind (VMM_MAN_TURNING or _ZIGZAG),
 * rudder and trigger [deg], duration [s] (< 0: the manoeuvre's default), sampled every dt_out
 * [s] into track (initialised here); fails the test when the simulation fails. Declared on the
 * types of vmm/host/manoeuvre.h. */
struct vmm_run;
struct vmm_ship;
struct vmm_model;
void vmm_test_simulate(struct vmm_run *track, const struct vmm_ship *ship, const struct vmm_model *model,
                       int kind, double rudder_deg, double trigger_deg, double duration, double dt_out);

/* A model's coefficient, standard error and flags by term name (fails the test when the model
 * has no such term). Declared on vmm_model from vmm/model.h. */
struct vmm_model;
double vmm_test_coef(const struct vmm_model *m, const char *name);
double vmm_test_se(struct vmm_model *m, const char *name);
unsigned char vmm_test_flag(struct vmm_model *m, const char *name);

#endif
