#include "testutil.h"

#include "vmm/model.h"
#include "vmm/config.h"
#include "vmm/host/manoeuvre.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

void vmm_assert_close_(double a, double b, double rel_tol, double abs_tol, const char *expr, const char *file,
                       int line)
{
    double tol = abs_tol + rel_tol * fabs(b);
    if (!(fabs(a - b) <= tol)) {
        print_error("%s:%d: %s = %.17g, expected %.17g (tol %.3g, diff %.3g)\n", file, line, expr, a, b, tol,
                    fabs(a - b));
        _fail(file, line);
    }
}

const char *vmm_test_prog(void)
{
    const char *p = getenv("VMM");
    return p && *p ? p : "build/vmm";
}

int vmm_test_run(char *out, size_t size, const char *fmt, ...)
{
    char cmd[8192];
    va_list ap;
    FILE *p;
    size_t len = 0;
    int st;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd - 8, fmt, ap);
    va_end(ap);
    strcat(cmd, " 2>&1");
    p = popen(cmd, "r");
    if (!p) return -1;
    if (out && size) {
        size_t k;
        while (len + 1 < size && (k = fread(out + len, 1, size - 1 - len, p)) > 0) len += k;
        out[len] = '\0';
    }
    {
        char sink[4096];
        while (fread(sink, 1, sizeof sink, p) > 0) {}
    }
    st = pclose(p);
    if (st == -1) return -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
}

int vmm_test_write(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    if (!f) return -1;
    fputs(text, f);
    return fclose(f);
}

/* The temporary directories this test process made, removed when it exits (atexit; not after
 * a crash, and not with VMM_TEST_KEEP=1 in the environment: then they stay for inspection). A
 * child the test forks and that exits does not remove its parent's directories. */
#define TMPDIR_MAX 512
static char tmpdirs[TMPDIR_MAX][32];
static size_t n_tmpdirs;
static pid_t tmpdirs_owner;

static void remove_tmpdirs(void)
{
    const char *keep = getenv("VMM_TEST_KEEP");
    size_t i;
    if (getpid() != tmpdirs_owner) return;
    if (keep && *keep && strcmp(keep, "0") != 0) {
        for (i = 0; i < n_tmpdirs; i++) fprintf(stderr, "VMM_TEST_KEEP: kept %s\n", tmpdirs[i]);
        return;
    }
    for (i = 0; i < n_tmpdirs; i++) vmm_test_rmtmp(tmpdirs[i]);
}

const char *vmm_test_tmpdir(void)
{
    static char buf[32];
    strcpy(buf, "/tmp/vmm-test-XXXXXX");
    if (!mkdtemp(buf)) return "/tmp";
    if (n_tmpdirs == 0 || tmpdirs_owner != getpid()) {
        if (tmpdirs_owner == 0) (void)atexit(remove_tmpdirs);
        tmpdirs_owner = getpid();
        n_tmpdirs = 0;
    }
    if (n_tmpdirs < TMPDIR_MAX) strcpy(tmpdirs[n_tmpdirs++], buf);
    return buf;
}

void vmm_test_rmtmp(const char *dir)
{
    char out[64];
    if (strncmp(dir, "/tmp/vmm-test-", 14) == 0) (void)vmm_test_run(out, sizeof out, "rm -rf '%s'", dir);
}

const char *vmm_test_kvlcc2_dir(void)
{
    static const char *dir = "data/kvlcc2/hsva";
    struct stat st;
    char p[256];
    snprintf(p, sizeof p, "%s/HSVA_CPMC_KVLCC2_Z_35_05.dat", dir);
    return stat(p, &st) == 0 ? dir : NULL;
}

static void test_find_term(const vmm_model *m, const char *name, vmm_dof *d, size_t *k)
{
    if (vmm_model_find_term(m, name, d, k) != VMM_OK) {
        print_error("model has no term %s\n", name);
        fail();
    }
}

double vmm_test_coef(const vmm_model *m, const char *name)
{
    vmm_dof d;
    size_t k;
    test_find_term(m, name, &d, &k);
    return (double)vmm_model_coef_c(m, d)[k];
}

double vmm_test_se(vmm_model *m, const char *name)
{
    vmm_dof d;
    size_t k;
    test_find_term(m, name, &d, &k);
    return (double)vmm_model_se(m, d)[k];
}

unsigned char vmm_test_flag(vmm_model *m, const char *name)
{
    vmm_dof d;
    size_t k;
    test_find_term(m, name, &d, &k);
    return vmm_model_flags(m, d)[k];
}

void vmm_test_simulate(vmm_run *track, const vmm_ship *ship, const vmm_model *model, int kind, double rudder_deg,
                       double trigger_deg, double duration, double dt_out)
{
    vmm_system sys;
    vmm_manoeuvre m;
    vmm_err err = VMM_ERR_INIT;
    assert_int_equal(vmm_system_init(&sys, ship, model, VMM_THRUST_GIVEN), VMM_OK);
    vmm_manoeuvre_default(&m, ship);
    m.kind = (vmm_manoeuvre_kind)kind;
    m.rudder = rudder_deg * VMM_DEG_D;
    m.trigger = trigger_deg * VMM_DEG_D;
    if (duration >= 0) m.duration = duration;
    m.dt_out = dt_out;
    vmm_run_init(track);
    if (vmm_manoeuvre_run(NULL, track, &sys, &m, NULL, NULL, &err)) fail_msg("%s", err.msg);
}
