/*
 * src/host/io.c -- ship files (*.ship) and parameter files (*.params), interfaces.md.
 * See include/vmm/host/io.h for the rules.
 */
#include "vmm/host/io.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "vmm/version.h"

#include "vmm/host/ofile.h"
#include "vmm/host/run.h"
#include "vmm/system.h"

#define TOK_MAX 4
#define QBUF    200

/* Relative tolerance when a fixed or tied value given in a file is compared with the derived one. */
#ifdef VMM_REAL_FLOAT
#define AGREE_TOL 1e-5
#else
#define AGREE_TOL 1e-9
#endif

typedef struct {
    const char *s;
    size_t n;
    size_t col; /* 1-based character column */
} tok;

/* A line iterator over text[0..len). */
typedef struct {
    const char *p, *end, *name;
    size_t line;
} lines;

/* Next non-blank line split into blank-separated tokens (comment removed). Returns the number
 * of tokens (> 0), 0 at the end, -1 on error (NUL byte, too many tokens: err set). */
static int next_line(lines *it, tok *t, int max, vmm_err *err)
{
    while (it->p < it->end) {
        const char *ls = it->p, *le, *ce, *q;
        int n = 0;
        it->line++;
        le = memchr(ls, '\n', (size_t)(it->end - ls));
        if (!le) le = it->end;
        it->p = le < it->end ? le + 1 : it->end;
        ce = memchr(ls, '#', (size_t)(le - ls));
        if (!ce) ce = le;
        if ((q = memchr(ls, '\0', (size_t)(ce - ls))) != NULL)
            return vmm_err_set(err, "%s:%zu:%zu: NUL byte in the text (binary file?)", it->name, it->line,
                               (size_t)(q - ls) + 1);
        q = ls;
        for (;;) {
            const char *b;
            while (q < ce && (*q == ' ' || *q == '\t' || *q == '\r' || *q == '\v' || *q == '\f')) q++;
            if (q >= ce) break;
            b = q;
            while (q < ce && !(*q == ' ' || *q == '\t' || *q == '\r' || *q == '\v' || *q == '\f')) q++;
            if (n >= max) {
                char qb[QBUF];
                vmm_quote(qb, sizeof qb, b, (size_t)(ce - b));
                return vmm_err_set(err,
                                   "%s:%zu:%zu: field '%.*s': unexpected text '%s' (expected at most "
                                   "%d items on a line)",
                                   it->name, it->line, (size_t)(b - ls) + 1, t[0].n < 64 ? (int)t[0].n : 64,
                                   t[0].s, qb, max);
            }
            t[n].s = b;
            t[n].n = (size_t)(q - b);
            t[n].col = (size_t)(b - ls) + 1;
            n++;
        }
        if (n > 0) return n;
    }
    return 0;
}

static int tok_eq(const tok *t, const char *lit)
{
    return strlen(lit) == t->n && !memcmp(t->s, lit, t->n);
}

/* Quoted name of a token, for messages. */
static const char *tq(char *buf, const tok *t)
{
    vmm_quote(buf, QBUF, t->s, t->n);
    return buf;
}

/* Parses a token as a finite number; error "file:line:col: field 'name': problem: 'text'". */
static int tok_number(double *v, const tok *t, const lines *it, const char *field, vmm_err *err)
{
    const char *why = "not a number";
    char qb[QBUF];
    if (vmm_parse_number(v, t->s, t->n, 0, &why))
        return vmm_err_set(err, "%s:%zu:%zu: field '%s': %s: '%s'", it->name, it->line, t->col, field, why,
                           tq(qb, t));
    return 0;
}

/* ------------------------------------------------------------------ ship files */

enum { SF_REAL = 0, SF_INT = 1 };
/* Checks: what a valid value must be. */
enum {
    CK_ANY = 0,
    CK_POS = 1,
    CK_NONNEG = 2,
    CK_UNIT = 3 /* 0 <= v < 1 */,
    CK_NONZERO = 4,
    CK_CB = 5 /* 0 < v <= 1 */
};

typedef struct {
    const char *name;
    size_t off;
    int type;
    int check;
    int group; /* 0 required, 1 propeller model group (all or none), 2 optional (rudder inflow:
                  default vmm_ship_rudder_defaults) */
    const char *what;
} ship_field;

#define SO(f) offsetof(vmm_ship, f)
static const ship_field ship_fields[] = {
    {"L", SO(L), SF_REAL, CK_POS, 0, "length between perpendiculars [m]"},
    {"B", SO(B), SF_REAL, CK_POS, 0, "beam [m]"},
    {"T", SO(T), SF_REAL, CK_POS, 0, "draught [m]"},
    {"CB", SO(CB), SF_REAL, CK_CB, 0, "block coefficient [-]"},
    {"volume", SO(volume), SF_REAL, CK_POS, 0, "displacement volume [m^3]"},
    {"m", SO(m), SF_REAL, CK_POS, 0, "mass [kg]"},
    {"I_z", SO(I_z), SF_REAL, CK_POS, 0, "yaw moment of inertia [kg m^2]"},
    {"x_G", SO(x_G), SF_REAL, CK_ANY, 0, "centre of gravity from midship [m]"},
    {"rho", SO(rho), SF_REAL, CK_POS, 0, "water density [kg/m^3]"},
    {"n_prop", SO(n_prop), SF_INT, CK_POS, 0, "number of propellers"},
    {"D", SO(D), SF_REAL, CK_POS, 0, "propeller diameter [m]"},
    {"x_p", SO(x_p), SF_REAL, CK_ANY, 0, "propeller position [m]"},
    {"x_r", SO(x_r), SF_REAL, CK_NONZERO, 0, "rudder position [m]"},
    {"w_p0", SO(w_p0), SF_REAL, CK_UNIT, 0, "wake fraction straight ahead [-]"},
    {"tdf", SO(tdf), SF_REAL, CK_UNIT, 0, "thrust deduction factor [-]"},
    {"lambda", SO(lambda), SF_REAL, CK_POS, 0, "model scale [-]"},
    {"speed", SO(speed), SF_REAL, CK_POS, 0, "default approach speed [m/s]"},
    {"rudder_rate", SO(rudder_rate), SF_REAL, CK_POS, 0, "default rudder rate [deg/s]"},
    {"kt0", SO(kt[0]), SF_REAL, CK_ANY, 1, "K_T polynomial, constant"},
    {"kt1", SO(kt[1]), SF_REAL, CK_ANY, 1, "K_T polynomial, J"},
    {"kt2", SO(kt[2]), SF_REAL, CK_ANY, 1, "K_T polynomial, J^2"},
    {"wake_c1_pos", SO(wake_pos[0]), SF_REAL, CK_ANY, 1, "wake C1 (delta), beta_p > 0"},
    {"wake_c2_pos", SO(wake_pos[1]), SF_REAL, CK_ANY, 1, "wake C2 (delta^2), beta_p > 0"},
    {"wake_c3_pos", SO(wake_pos[2]), SF_REAL, CK_ANY, 1, "wake C3 (beta_p^2), beta_p > 0"},
    {"wake_c4_pos", SO(wake_pos[3]), SF_REAL, CK_ANY, 1, "wake C4 (u) [s/m], beta_p > 0"},
    {"wake_c1_neg", SO(wake_neg[0]), SF_REAL, CK_ANY, 1, "wake C1 (delta), beta_p <= 0"},
    {"wake_c2_neg", SO(wake_neg[1]), SF_REAL, CK_ANY, 1, "wake C2 (delta^2), beta_p <= 0"},
    {"wake_c3_neg", SO(wake_neg[2]), SF_REAL, CK_ANY, 1, "wake C3 (beta_p^2), beta_p <= 0"},
    {"wake_c4_neg", SO(wake_neg[3]), SF_REAL, CK_ANY, 1, "wake C4 (u) [s/m], beta_p <= 0"},
    {"rudder_eps", SO(rudder_eps), SF_REAL, CK_ANY, 2, "rudder flow-speed ratio epsilon, in (0, 3] [-]"},
    {"rudder_kappa", SO(rudder_kappa), SF_REAL, CK_ANY, 2, "rudder slipstream factor kappa, in [0, 1] [-]"},
    {"rudder_eta", SO(rudder_eta), SF_REAL, CK_ANY, 2, "D / H_R, in (0, 1] [-]"},
    {"rudder_gamma_p", SO(rudder_gamma_p), SF_REAL, CK_ANY, 2,
     "flow straightening, beta_R > 0, in [0, 2] [-]"},
    {"rudder_gamma_m", SO(rudder_gamma_m), SF_REAL, CK_ANY, 2,
     "flow straightening, beta_R < 0, in [0, 2] [-]"},
    {"rudder_l_R", SO(rudder_l_R), SF_REAL, CK_ANY, 2, "l_R' of beta_R = beta - l_R' r', in [-2, 0] [-]"},
    {"rudder_a_H", SO(rudder_a_H), SF_REAL, CK_ANY, 2, "hull force increase a_H, in [0, 1) [-]"},
    {"rudder_x_H", SO(rudder_x_H), SF_REAL, CK_ANY, 2, "its position x_H' (by L), in [-1, 1] [-]"},
};
#define NSHIP (sizeof ship_fields / sizeof ship_fields[0])

static const char *check_problem(int check, double v)
{
    switch (check) {
    case CK_POS:
        return v > 0 ? NULL : (v == 0 ? "must be positive, is zero" : "must be positive, is negative");
    case CK_NONNEG: return v >= 0 ? NULL : "must not be negative";
    case CK_UNIT: return (v >= 0 && v < 1) ? NULL : "must be in [0, 1)";
    case CK_NONZERO: return v != 0 ? NULL : "must not be zero";
    case CK_CB: return (v > 0 && v <= 1) ? NULL : "must be in (0, 1]";
    default: return NULL;
    }
}

/* The shortest %g of a vmm_real that reads back as the same vmm_real (float: 0.001, not
 * 0.0010000000474974513), for messages. buf: at least 32 chars. */
static const char *real_g(char *buf, vmm_real v)
{
    int prec;
    for (prec = 6; prec < 17; prec++) {
        snprintf(buf, 32, "%.*g", prec, (double)v);
        if ((vmm_real)strtod(buf, NULL) == v) return buf;
    }
    return vmm_shortest_g(buf, (double)v);
}

int vmm_ship_rudder_defaults(vmm_ship *ship)
{
    if (!ship) return -1;
    ship->rudder_eps = VMM_R(1.09);
    ship->rudder_kappa = VMM_R(0.50);
    ship->rudder_eta = VMM_R(0.626);
    ship->rudder_gamma_p = VMM_R(0.640);
    ship->rudder_gamma_m = VMM_R(0.395);
    ship->rudder_l_R = VMM_R(-0.710);
    ship->rudder_a_H = VMM_R(0.312);
    ship->rudder_x_H = VMM_R(-0.464);
    return 0;
}

/* Why vmm_ship_rudder_check refused a ship (rst, the field bad it names), for messages:
 * "field 'NAME': ...". */
static const char *rudder_problem(char *buf, size_t size, const vmm_ship *ship, vmm_status rst,
                                  const char *bad)
{
    char b1[32], b2[32], b3[32];
    size_t k;
    for (k = 0; k < NSHIP && strcmp(ship_fields[k].name, bad); k++) {}
    if (k == NSHIP) snprintf(buf, size, "field '%s': out of range for the rudder terms", bad);
    else if (rst == VMM_ESINGULAR)
        snprintf(buf, size,
                 "field '%s': x_r' + a_H x_H' = %s with x_r' = %s (x_r / L), a_H = %s: the rudder "
                 "tie Yrudder = Nrudder (1 + a_H) / (x_r' + a_H x_H') needs it non-zero and of x_r''s sign",
                 bad, real_g(b1, ship->x_r / ship->L + ship->rudder_a_H * ship->rudder_x_H),
                 real_g(b2, ship->x_r / ship->L), real_g(b3, ship->rudder_a_H));
    else
        snprintf(buf, size, "field '%s': out of range (%s%s): %s", bad, ship_fields[k].what,
                 !strcmp(bad, "D") ? "; the rudder inflow's slipstream needs it in (0, 127]" : "",
                 real_g(b1, *(const vmm_real *)(const void *)((const char *)ship + ship_fields[k].off)));
    return buf;
}

int vmm_ship_rudder_problem(char *buf, size_t size, const vmm_ship *ship, const char **field)
{
    const char *bad = NULL;
    vmm_status rst;
    if (!buf || !size) return -1;
    buf[0] = '\0';
    if (field) *field = NULL;
    if (!ship) return -1;
    rst = vmm_ship_rudder_check(ship, &bad);
    if (rst == VMM_OK) return 0;
    if (!bad) bad = "rudder_eps";
    if (field) *field = bad;
    rudder_problem(buf, size, ship, rst, bad);
    return -1;
}

int vmm_ship_parse(vmm_ship *ship, const char *text, size_t len, const char *name, vmm_err *err)
{
    lines it;
    tok t[TOK_MAX];
    size_t seen[NSHIP];
    size_t k, ngroup = 0;
    int n;
    char qb[QBUF];
    if (!name) name = "<memory>";
    if (!ship) return vmm_err_set(err, "%s: no ship given", name);
    memset(ship, 0, sizeof *ship);
    (void)vmm_ship_rudder_defaults(ship);
    memset(seen, 0, sizeof seen);
    it.p = text;
    it.end = text ? text + len : text;
    it.name = name;
    it.line = 0;
    while ((n = next_line(&it, t, 2, err)) != 0) {
        double v;
        const char *why;
        const ship_field *f = NULL;
        if (n < 0) return -1;
        for (k = 0; k < NSHIP; k++)
            if (tok_eq(&t[0], ship_fields[k].name)) {
                f = &ship_fields[k];
                break;
            }
        if (!f)
            return vmm_err_set(
                err,
                "%s:%zu:%zu: field '%s': unknown name (a ship file names L B T CB volume m "
                "I_z x_G rho n_prop D x_p x_r w_p0 tdf lambda speed rudder_rate, and optionally "
                "kt0 kt1 kt2 wake_c1_pos..wake_c4_pos wake_c1_neg..wake_c4_neg, and the rudder "
                "inflow rudder_eps rudder_kappa rudder_eta rudder_gamma_p rudder_gamma_m rudder_l_R "
                "rudder_a_H rudder_x_H)",
                name, it.line, t[0].col, tq(qb, &t[0]));
        if (seen[k])
            return vmm_err_set(err, "%s:%zu:%zu: field '%s': duplicate (first given on line %zu)", name,
                               it.line, t[0].col, f->name, seen[k]);
        if (n < 2) return vmm_err_set(err, "%s:%zu: field '%s': value missing", name, it.line, f->name);
        if (tok_number(&v, &t[1], &it, f->name, err)) return -1;
        if (!isfinite((double)(vmm_real)v))
            return vmm_err_set(err, "%s:%zu:%zu: field '%s': out of range for the %s build: '%s'", name,
                               it.line, t[1].col, f->name, VMM_REAL_NAME, tq(qb, &t[1]));
        if ((why = check_problem(f->check, v)) != NULL)
            return vmm_err_set(err, "%s:%zu:%zu: field '%s': %s (%s): %s", name, it.line, t[1].col, f->name,
                               why, f->what, tq(qb, &t[1]));
        if (f->type == SF_INT) {
            if (v != floor(v) || v > 64)
                return vmm_err_set(err, "%s:%zu:%zu: field '%s': must be a whole number from 1 to 64: '%s'",
                                   name, it.line, t[1].col, f->name, tq(qb, &t[1]));
            *(int *)(void *)((char *)ship + f->off) = (int)v;
        } else {
            *(vmm_real *)(void *)((char *)ship + f->off) = (vmm_real)v;
        }
        seen[k] = it.line;
        if (f->group == 1) ngroup++;
    }
    {
        int any = 0;
        for (k = 0; k < NSHIP; k++) any |= seen[k] != 0;
        if (!any)
            return vmm_err_set(err, "%s:%zu: empty ship file (no 'name value' lines)", name,
                               it.line ? it.line : 1);
    }
    for (k = 0; k < NSHIP; k++)
        if (!ship_fields[k].group && !seen[k])
            return vmm_err_set(err, "%s:%zu: field '%s': missing (%s): not given in the file's %zu lines",
                               name, it.line ? it.line : 1, ship_fields[k].name, ship_fields[k].what,
                               it.line);
    if (ngroup) {
        for (k = 0; k < NSHIP; k++)
            if (ship_fields[k].group == 1 && !seen[k]) {
                size_t first = 0, j;
                for (j = 0; j < NSHIP; j++)
                    if (ship_fields[j].group == 1 && seen[j]) {
                        first = j;
                        break;
                    }
                return vmm_err_set(err,
                                   "%s:%zu: field '%s': missing; the propeller model is all or none "
                                   "(kt0 kt1 kt2 and wake_c1..c4 _pos/_neg), and '%s' is given on line %zu",
                                   name, it.line, ship_fields[k].name, ship_fields[first].name, seen[first]);
            }
        ship->has_propeller = 1;
    }
    {
        vmm_ship_issue is;
        vmm_status st;
        if (vmm_ship_plausible(ship, &is) != VMM_OK) {
            char b1[32], b2[32], b3[32];
            for (k = 0; k < NSHIP && strcmp(ship_fields[k].name, is.field); k++) {}
            return vmm_err_set(err,
                               "%s:%zu: field '%s': implausible: %s = %s, the plausible range is [%s, %s] "
                               "(README, \"Bad input\")",
                               name, k < NSHIP ? seen[k] : it.line, is.field, is.ratio, real_g(b1, is.value),
                               real_g(b2, is.lo), real_g(b3, is.hi));
        }
        st = vmm_ship_check(ship);
        if (st != VMM_OK) return vmm_err_set(err, "%s: the ship is not usable: %s", name, vmm_status_str(st));
    }
    {
        /* the rudder inflow (vmm_ship_rudder_check) when the file gives one of its fields: the
           defaults of a file that gives none are no error of the file (a ship with x_r' of 0.1 or
           D of 200 m is usable without the rudder term; the rudder term refuses it, naming the
           field: vmm_model_add_term_list) */
        size_t first = 0;
        for (k = 0; k < NSHIP; k++)
            if (ship_fields[k].group == 2 && seen[k] && (!first || seen[k] < first)) first = seen[k];
        if (first) {
            const char *bad = NULL;
            const vmm_status rst = vmm_ship_rudder_check(ship, &bad);
            if (rst != VMM_OK && bad) {
                char why[400];
                for (k = 0; k < NSHIP && strcmp(ship_fields[k].name, bad); k++) {}
                return vmm_err_set(err, "%s:%zu: %s%s", name, k < NSHIP && seen[k] ? seen[k] : first,
                                   rudder_problem(why, sizeof why, ship, rst, bad),
                                   k < NSHIP && !seen[k] ? " (the field not given: its default)" : "");
            }
        }
    }
    return 0;
}

int vmm_ship_read(vmm_ship *ship, const char *path, vmm_err *err)
{
    char *text;
    size_t len;
    int rc;
    if (vmm_read_file(&text, &len, path, err)) return -1;
    rc = vmm_ship_parse(ship, text, len, path, err);
    free(text);
    return rc;
}

int vmm_ship_fprint(FILE *f, const vmm_ship *ship)
{
    size_t k;
    vmm_ship def;
    int rudder_set = 0;
    memset(&def, 0, sizeof def);
    (void)vmm_ship_rudder_defaults(&def);
    /* the rudder inflow: only the fields that differ from the defaults, none when all are 0
       (a ship built in memory, whose rudder inflow is unset) */
    for (k = 0; k < NSHIP; k++)
        if (ship_fields[k].group == 2 &&
            *(const vmm_real *)(const void *)((const char *)ship + ship_fields[k].off) != 0)
            rudder_set = 1;
    for (k = 0; k < NSHIP; k++) {
        const ship_field *sf = &ship_fields[k];
        if (sf->group == 1 && !ship->has_propeller) continue;
        if (sf->group == 2) {
            const vmm_real v = *(const vmm_real *)(const void *)((const char *)ship + sf->off);
            if (!rudder_set || v == *(const vmm_real *)(const void *)((const char *)&def + sf->off)) continue;
        }
        if (sf->type == SF_INT)
            fprintf(f, "%-12s %d\n", sf->name, *(const int *)(const void *)((const char *)ship + sf->off));
        else {
            char b[32];
            fprintf(
                f, "%-12s %s  # %s\n", sf->name,
                vmm_shortest_g(b, (double)*(const vmm_real *)(const void *)((const char *)ship + sf->off)),
                sf->what);
        }
    }
    return ferror(f) ? -1 : 0;
}

int vmm_ship_write(const vmm_ship *ship, const char *path, vmm_err *err)
{
    vmm_ofile o;
    if (!ship || !path) return vmm_err_set(err, "%s: nothing to write", path ? path : "<null>");
    if (vmm_ofile_open(&o, path, err)) return -1;
    fprintf(o.f, "# vmm ship file: name value, SI at model scale, x positions from midship (forward +)\n");
    if (vmm_ship_fprint(o.f, ship)) {
        int regular = !o.is_stdout && !o.is_direct; /* a device or FIFO was written in place */
        vmm_ofile_discard(&o);
        return vmm_err_set(err, "%s: write error%s", path,
                           regular ? " (the previous file, if any, is unchanged)" : "");
    }
    return vmm_ofile_commit(&o, err);
}

/* ------------------------------------------------------------------ parameter files */

static const char *const added_names[5] = {"Xudot", "Yvdot", "Yrdot", "Nvdot", "Nrdot"};

static vmm_real *added_ptr(vmm_model *m, int i)
{
    switch (i) {
    case 0: return &m->Xudot;
    case 1: return &m->Yvdot;
    case 2: return &m->Yrdot;
    case 3: return &m->Nvdot;
    default: return &m->Nrdot;
    }
}

static int agrees(double a, double b)
{
    return fabs(a - b) <= AGREE_TOL * (fabs(a) > fabs(b) ? fabs(a) : fabs(b)) + 1e-300;
}

/* ---- term lists of custom models ('terms' lines, --terms / --add-terms) ---- */

/* Tokens on a parameter-file line: 'terms' lines name many terms. */
#define PARAMS_TOK 96

/* The catalogue's names, space separated, for messages. */
static const char *catalogue_names(char *buf, size_t size)
{
    size_t len = 0, k;
    int d;
    buf[0] = '\0';
    for (d = 0; d < 2; d++) {
        len += (size_t)snprintf(buf + len, len < size ? size - len : 0, "%s", d ? "; Y and N:" : "X:");
        for (k = 0; k < vmm_catalogue_nterms((vmm_dof)d); k++) {
            char nm[VMM_NAME_MAX];
            if (vmm_catalogue_term_name(nm, sizeof nm, (vmm_dof)d, k) != VMM_OK) continue;
            len += (size_t)snprintf(buf + len, len < size ? size - len : 0, " %s", nm);
        }
    }
    snprintf(buf + len, len < size ? size - len : 0, " and the same with N");
    return buf;
}

/* Why vmm_model_add_term refused a name (st != VMM_OK), for messages; ship (NULL: not a rudder
 * term) names the rudder inflow's field vmm_ship_rudder_check refuses. */
static const char *term_problem(char *buf, size_t size, vmm_status st, const vmm_model *model,
                                const vmm_ship *ship)
{
    char cat[1024];
    char why[400];
    if (st == VMM_EFORMAT)
        snprintf(buf, size,
                 "unknown term (a term is X, Y or N followed by the monomial's factors in the order "
                 "thrust u v r delta, e.g. Yvvv Nvvdelta Xvvvv, or X0 Y0 N0 for a constant)");
    else if (st == VMM_ENOTFOUND)
        snprintf(buf, size, "not in the catalogue of terms (%s)", catalogue_names(cat, sizeof cat));
    else if (st == VMM_ERANGE)
        snprintf(buf, size, "too many terms: a model holds at most %d X terms and %d Y/N monomials",
                 VMM_MAX_TERMS, VMM_MAX_TERMS);
    else if (st == VMM_EINVAL && model && model->linear_eom)
        snprintf(buf, size, "the linear model (lvmm) takes no added terms");
    else if ((st == VMM_EINVAL || st == VMM_ENONFINITE || st == VMM_ESINGULAR) && ship &&
             vmm_ship_rudder_problem(why, sizeof why, ship, NULL))
        snprintf(buf, size, "cannot add it: the ship's rudder inflow: %s", why);
    else if (st == VMM_EINVAL || st == VMM_ENONFINITE)
        snprintf(buf, size,
                 "cannot add it: %s (a rudder term needs the ship's rudder inflow: rudder_eps "
                 "rudder_kappa rudder_eta rudder_gamma_p rudder_gamma_m rudder_l_R rudder_a_H rudder_x_H "
                 "in range)",
                 vmm_status_str(st));
    else snprintf(buf, size, "cannot add it: %s", vmm_status_str(st));
    return buf;
}

/* Adds one named term: -1 with "PREFIX: field 'NAME': ..." when refused or a duplicate of an
 * earlier name of the same list (named[][]: 0, or the 1-based position, item or line `unit`, it
 * was named at). */
static int add_named_term(vmm_model *model, const vmm_ship *ship, const char *nm,
                          size_t named[3][VMM_MAX_TERMS], size_t pos, const char *unit, const char *prefix,
                          vmm_err *err)
{
    char why[1400];
    vmm_dof dof;
    size_t k;
    vmm_status st = vmm_model_add_term(model, ship, nm);
    if (st != VMM_OK) {
        vmm_monomial e;
        /* a rudder term's refusal names the ship's field (the ship passed for it only) */
        const int rudder = vmm_term_parse(&dof, &e, nm) == VMM_OK && vmm_monomial_is_rudder(&e);
        return vmm_err_set(err, "%s: field '%s': %s", prefix, nm,
                           term_problem(why, sizeof why, st, model, rudder ? ship : NULL));
    }
    if (vmm_model_find_term(model, nm, &dof, &k) != VMM_OK)
        return vmm_err_set(err, "%s: field '%s': cannot add it", prefix, nm);
    if (named[dof][k])
        return vmm_err_set(err, "%s: field '%s': duplicate term (first named %s %zu)", prefix, nm, unit,
                           named[dof][k]);
    named[dof][k] = pos;
    return 0;
}

size_t vmm_list_next(const char **p, const char **item)
{
    const char *s = *p;
    size_t n = 0;
    while (*s == ' ' || *s == ',' || *s == '\t') s++;
    while (s[n] && s[n] != ' ' && s[n] != ',' && s[n] != '\t') n++;
    *item = s;
    *p = s + n;
    return n;
}

size_t vmm_list_next_name(char *name, size_t size, const char **p, const char **item)
{
    const size_t n = vmm_list_next(p, item);
    if (size == 0) return n;
    if (n < size) {
        memcpy(name, *item, n);
        name[n] = '\0';
    } else
        name[0] = '\0';
    return n;
}

int vmm_model_add_term_list(vmm_model *model, const vmm_ship *ship, const char *list, const char *what,
                            vmm_err *err)
{
    size_t named[3][VMM_MAX_TERMS];
    size_t pos = 0;
    const char *p = list;
    char prefix[96];
    if (!model || !ship || !list) return vmm_err_set(err, "%s: no term list", what ? what : "terms");
    memset(named, 0, sizeof named);
    for (;;) {
        const char *b;
        char nm[VMM_NAME_MAX + 1];
        const size_t n = vmm_list_next_name(nm, sizeof nm, &p, &b);
        if (!n) break;
        pos++;
        snprintf(prefix, sizeof prefix, "%s: item %zu", what ? what : "terms", pos);
        if (n > VMM_NAME_MAX) {
            char qb[QBUF], why[1400];
            vmm_quote(qb, sizeof qb, b, n);
            return vmm_err_set(err, "%s: field '%s': %s", prefix, qb,
                               term_problem(why, sizeof why, VMM_EFORMAT, model, NULL));
        }
        if (add_named_term(model, ship, nm, named, pos, "as item", prefix, err)) return -1;
    }
    if (pos == 0) return vmm_err_set(err, "%s: no term named", what ? what : "terms");
    return 0;
}

/* The values a kind's initialisation gives (fixed terms), for the agreement checks. */
static void params_snapshot(const vmm_model *model, double given[3][VMM_MAX_TERMS],
                            vmm_real fixed0[3][VMM_MAX_TERMS])
{
    int d;
    size_t k;
    for (d = 0; d < 3; d++) {
        const vmm_real *c = vmm_model_coef_c(model, (vmm_dof)d);
        for (k = 0; k < vmm_model_nterms(model, (vmm_dof)d); k++) {
            given[d][k] = (double)c[k];
            fixed0[d][k] = c[k];
        }
    }
}

/* A 'terms NAME NAME ...' line of a custom model: every name added (errors at its column). */
static int params_terms_line(vmm_model *model, const vmm_ship *ship, const tok *t, int n, const lines *it,
                             size_t named[3][VMM_MAX_TERMS], vmm_err *err)
{
    int i;
    for (i = 1; i < n; i++) {
        char nm[VMM_NAME_MAX + 1], qb[QBUF], prefix[QBUF + 64];
        snprintf(prefix, sizeof prefix, "%s:%zu:%zu", it->name, it->line, t[i].col);
        if (t[i].n > VMM_NAME_MAX) {
            char why[1400];
            return vmm_err_set(err, "%s: field '%s': %s", prefix, tq(qb, &t[i]),
                               term_problem(why, sizeof why, VMM_EFORMAT, model, NULL));
        }
        memcpy(nm, t[i].s, t[i].n);
        nm[t[i].n] = '\0';
        if (add_named_term(model, ship, nm, named, it->line, "on line", prefix, err)) return -1;
    }
    if (n < 2)
        return vmm_err_set(err, "%s:%zu: field 'terms': no term named (expected 'terms NAME NAME ...')",
                           it->name, it->line);
    return 0;
}

/* "rudder_delay T": the rudder-force delay [s], 0 <= T <= 5 (vmm_model.rudder_delay) */
static int parse_rudder_delay(vmm_model *model, const tok *t, int n, const lines *it, size_t *seen_line,
                              vmm_err *err)
{
    double v;
    if (*seen_line)
        return vmm_err_set(err, "%s:%zu: field 'rudder_delay': duplicate (first given on line %zu)", it->name,
                           it->line, *seen_line);
    if (n != 2)
        return vmm_err_set(err, "%s:%zu: field 'rudder_delay': expected 'rudder_delay SECONDS'", it->name,
                           it->line);
    if (tok_number(&v, &t[1], it, "rudder_delay", err)) return -1;
    if (!(v >= 0 && v <= 5))
        return vmm_err_set(err, "%s:%zu:%zu: field 'rudder_delay': %g s is not within 0..5 s", it->name,
                           it->line, t[1].col, v);
    model->rudder_delay = (vmm_real)v;
    *seen_line = it->line;
    return 0;
}

int vmm_params_parse(vmm_model *model, const vmm_ship *ship, const char *text, size_t len, const char *name,
                     vmm_err *err)
{
    lines it;
    tok t[PARAMS_TOK];
    size_t seen[3][VMM_MAX_TERMS];
    size_t seen_added[5];
    size_t named[3][VMM_MAX_TERMS];
    double given[3][VMM_MAX_TERMS];
    vmm_real fixed0[3][VMM_MAX_TERMS];
    size_t model_line = 0, ties_line = 0, terms_line = 0, value_line = 0, delay_line = 0;
    vmm_status st;
    int n, d;
    size_t k;
    char qb[QBUF];
    if (!name) name = "<memory>";
    if (!model || !ship) return vmm_err_set(err, "%s: no model or ship given", name);
    memset(seen, 0, sizeof seen);
    memset(seen_added, 0, sizeof seen_added);
    memset(named, 0, sizeof named);
    it.p = text;
    it.end = text ? text + len : text;
    it.name = name;
    it.line = 0;
    while ((n = next_line(&it, t, PARAMS_TOK, err)) != 0) {
        vmm_dof dof;
        double v, se = 0.0;
        int ai = -1;
        char nm[VMM_NAME_MAX + 1];
        if (n < 0) return -1;
        if (!model_line) {
            vmm_model_kind kind;
            char kn[16];
            if (!tok_eq(&t[0], "model"))
                return vmm_err_set(err,
                                   "%s:%zu:%zu: field 'model': the first line must be 'model "
                                   "lvmm|avmm|mavmm|custom', found '%s'",
                                   name, it.line, t[0].col, tq(qb, &t[0]));
            if (n != 2)
                return vmm_err_set(err, "%s:%zu: field 'model': expected 'model lvmm|avmm|mavmm|custom'",
                                   name, it.line);
            if (t[1].n >= sizeof kn ||
                (memcpy(kn, t[1].s, t[1].n), kn[t[1].n] = '\0', vmm_model_kind_parse(&kind, kn) != VMM_OK))
                return vmm_err_set(err,
                                   "%s:%zu:%zu: field 'model': unknown model '%s' (lvmm, avmm, mavmm or "
                                   "custom)",
                                   name, it.line, t[1].col, tq(qb, &t[1]));
            st = vmm_model_init(model, kind, ship);
            if (st != VMM_OK)
                return vmm_err_set(err, "%s:%zu: field 'model': cannot set up the model for this ship: %s",
                                   name, it.line, vmm_status_str(st));
            model_line = it.line;
            params_snapshot(model, given, fixed0);
            continue;
        }
        if (tok_eq(&t[0], "terms")) {
            /* a custom model's terms, before any value (README, parameter files) */
            if (model->kind != VMM_CUSTOM)
                return vmm_err_set(err,
                                   "%s:%zu:%zu: field 'terms': only a 'model custom' file lists its terms "
                                   "(the %s model's terms are fixed)",
                                   name, it.line, t[0].col, vmm_model_kind_name(model->kind));
            if (value_line)
                return vmm_err_set(err,
                                   "%s:%zu:%zu: field 'terms': must come before the values (line %zu "
                                   "gives one)",
                                   name, it.line, t[0].col, value_line);
            if (params_terms_line(model, ship, t, n, &it, named, err)) return -1;
            params_snapshot(model, given, fixed0);
            terms_line = it.line;
            continue;
        }
        if (n > 3) {
            char qb2[QBUF];
            vmm_quote(qb2, sizeof qb2, t[3].s, (size_t)(t[n - 1].s + t[n - 1].n - t[3].s));
            return vmm_err_set(err,
                               "%s:%zu:%zu: field '%s': unexpected text '%s' (expected at most 3 items on a "
                               "line)",
                               name, it.line, t[3].col, tq(qb, &t[0]), qb2);
        }
        if (tok_eq(&t[0], "model"))
            return vmm_err_set(err, "%s:%zu: field 'model': duplicate (first given on line %zu)", name,
                               it.line, model_line);
        if (tok_eq(&t[0], "ties")) {
            /* "ties rudder" (the default, method sec. 4) or "ties none" (e.g. the sec. 6 model) */
            if (ties_line)
                return vmm_err_set(err, "%s:%zu: field 'ties': duplicate (first given on line %zu)", name,
                                   it.line, ties_line);
            if (n != 2 || !(tok_eq(&t[1], "rudder") || tok_eq(&t[1], "none")))
                return vmm_err_set(err, "%s:%zu: field 'ties': expected 'ties rudder' or 'ties none'", name,
                                   it.line);
            for (k = 0; k < vmm_model_nterms(model, VMM_DOF_Y); k++)
                if (seen[VMM_DOF_Y][k])
                    return vmm_err_set(err, "%s:%zu: field 'ties': must come before the coefficients", name,
                                       it.line);
            if (terms_line)
                return vmm_err_set(err, "%s:%zu: field 'ties': must come before the 'terms' lines (line %zu)",
                                   name, it.line, terms_line);
            vmm_model_set_ties(model, tok_eq(&t[1], "rudder"));
            ties_line = it.line;
            continue;
        }
        if (tok_eq(&t[0], "rudder_delay")) {
            if (parse_rudder_delay(model, t, n, &it, &delay_line, err)) return -1;
            continue;
        }
        if (t[0].n > VMM_NAME_MAX)
            return vmm_err_set(err, "%s:%zu:%zu: field '%s': unknown coefficient name", name, it.line,
                               t[0].col, tq(qb, &t[0]));
        memcpy(nm, t[0].s, t[0].n);
        nm[t[0].n] = '\0';
        for (d = 0; d < 5; d++)
            if (!strcmp(nm, added_names[d])) ai = d;
        if (ai < 0 && model->kind == VMM_CUSTOM && !terms_line)
            return vmm_err_set(err,
                               "%s:%zu:%zu: field 'terms': missing; a custom model names its terms on 'terms "
                               "NAME NAME ...' lines before the values",
                               name, it.line, t[0].col);
        if (ai < 0 && model->kind == VMM_CUSTOM && vmm_model_find_term(model, nm, &dof, &k) != VMM_OK) {
            vmm_monomial e;
            if (vmm_term_parse(&dof, &e, nm) == VMM_OK)
                return vmm_err_set(err,
                                   "%s:%zu:%zu: field '%s': not among this custom model's terms (name it on "
                                   "a 'terms' line before the values)",
                                   name, it.line, t[0].col, nm);
        }
        if (ai < 0 && vmm_model_find_term(model, nm, &dof, &k) != VMM_OK)
            return vmm_err_set(
                err,
                "%s:%zu:%zu: field '%s': unknown coefficient name for the %s model "
                "(names spell the monomial, e.g. Xuu Yvvdelta Nthrustdelta; added masses Xudot "
                "Yvdot Yrdot Nvdot Nrdot)",
                name, it.line, t[0].col, tq(qb, &t[0]), vmm_model_kind_name(model->kind));
        if (ai >= 0 ? seen_added[ai] != 0 : seen[dof][k] != 0)
            return vmm_err_set(err, "%s:%zu:%zu: field '%s': duplicate (first given on line %zu)", name,
                               it.line, t[0].col, nm, ai >= 0 ? seen_added[ai] : seen[dof][k]);
        if (n < 2) return vmm_err_set(err, "%s:%zu: field '%s': value missing", name, it.line, nm);
        value_line = it.line;
        if (tok_number(&v, &t[1], &it, nm, err)) return -1;
        if (!isfinite((double)(vmm_real)v))
            return vmm_err_set(err, "%s:%zu:%zu: field '%s': out of range for the %s build: '%s'", name,
                               it.line, t[1].col, nm, VMM_REAL_NAME, tq(qb, &t[1]));
        if (!(fabs(v) < VMM_PARAMS_COEF_MAX))
            return vmm_err_set(err,
                               "%s:%zu:%zu: field '%s': implausible: |%s| must be below %g in prime units "
                               "(README, \"Bad input\")",
                               name, it.line, t[1].col, nm, tq(qb, &t[1]), VMM_PARAMS_COEF_MAX);
        if (n == 3) {
            const char *why = "not a number";
            if (vmm_parse_number(&se, t[2].s, t[2].n, 0, &why))
                return vmm_err_set(err, "%s:%zu:%zu: field '%s': standard error: %s: '%s'", name, it.line,
                                   t[2].col, nm, why, tq(qb, &t[2]));
            if (se < 0)
                return vmm_err_set(err, "%s:%zu:%zu: field '%s': standard error must not be negative: '%s'",
                                   name, it.line, t[2].col, nm, tq(qb, &t[2]));
        }
        if (ai >= 0) {
            if (n == 3 && se != 0)
                return vmm_err_set(err, "%s:%zu:%zu: field '%s': added masses take no standard error", name,
                                   it.line, t[2].col, nm);
            *added_ptr(model, ai) = (vmm_real)v;
            seen_added[ai] = it.line;
            continue;
        }
        {
            unsigned char fl = vmm_model_flags(model, dof)[k];
            char b1[32], b2[32];
            if (fl == VMM_TERM_FIXED && !agrees(v, given[dof][k]))
                return vmm_err_set(err,
                                   "%s:%zu:%zu: field '%s': fixed term: the file gives %s but the ship "
                                   "fixes it at %s (%s); remove the line or make it agree",
                                   name, it.line, t[1].col, nm, vmm_shortest_g(b1, v),
                                   vmm_shortest_g(b2, given[dof][k]),
                                   dof == VMM_DOF_X ? "1 - tdf" : "0 on a twin-screw ship");
            vmm_model_coef(model, dof)[k] = (vmm_real)v;
            vmm_model_se(model, dof)[k] = (vmm_real)se;
            given[dof][k] = v;
            seen[dof][k] = it.line;
        }
    }
    if (!model_line)
        return vmm_err_set(err,
                           "%s:%zu: field 'model': missing; the first line must be 'model "
                           "lvmm|avmm|mavmm|custom'",
                           name, it.line ? it.line : 1);
    if (model->kind == VMM_CUSTOM && !terms_line)
        return vmm_err_set(err,
                           "%s:%zu: field 'terms': missing; a custom model names its terms on 'terms NAME "
                           "NAME ...' lines after the model line",
                           name, model_line);
    /* fixed terms keep the ship's values exactly */
    for (d = 0; d < 3; d++) {
        vmm_real *c = vmm_model_coef(model, (vmm_dof)d);
        const unsigned char *fl = vmm_model_flags(model, (vmm_dof)d);
        for (k = 0; k < vmm_model_nterms(model, (vmm_dof)d); k++)
            if (fl[k] == VMM_TERM_FIXED) c[k] = fixed0[d][k];
    }
    st = vmm_model_apply_ties(model);
    if (st != VMM_OK)
        return vmm_err_set(err, "%s: applying the rudder ties failed: %s", name, vmm_status_str(st));
    /* positive effective masses: m' - Xudot' > 0 and the sway-yaw mass matrix
       [[m' - Yvdot', m' x_G' - Yrdot'], [m' x_G' - Nvdot', I_z' - Nrdot']] positive definite
       (diagonal > 0 and determinant > 0); vmm_system_init computes them */
    {
        vmm_system *sy = malloc(sizeof *sy);
        const char *why = NULL, *field = "Yvdot";
        char b1[32], b2[32], b3[32];
        if (!sy) return vmm_err_set(err, "%s: out of memory", name);
        st = vmm_system_init(sy, ship, model, VMM_THRUST_GIVEN);
        if (st != VMM_OK && st != VMM_ESINGULAR) {
            free(sy);
            return vmm_err_set(err, "%s: the model is not usable with this ship: %s", name,
                               vmm_status_str(st));
        }
        if (!((double)sy->Mu > 0)) {
            field = "Xudot";
            why = "the effective surge mass m' - Xudot' must be positive";
        } else if (!((double)sy->Mvv > 0)) {
            why = "the effective sway mass m' - Yvdot' must be positive";
        } else if (!((double)sy->Mrr > 0)) {
            field = "Nrdot";
            why = "the effective yaw inertia I_z' - Nrdot' must be positive";
        } else if (st == VMM_ESINGULAR || !((double)sy->S > 0)) {
            field = seen_added[2] ? "Yrdot" : seen_added[3] ? "Nvdot" : "Yvdot";
            why = "the sway-yaw mass matrix [[m' - Yvdot', m' x_G' - Yrdot'], [m' x_G' - Nvdot', I_z' - "
                  "Nrdot']] "
                  "must be positive definite (its determinant is not positive)";
        }
        if (why) {
            size_t line = model_line;
            for (d = 0; d < 5; d++)
                if (!strcmp(added_names[d], field) && seen_added[d]) line = seen_added[d];
            vmm_err_set(err,
                        "%s:%zu: field '%s': implausible: %s (m' - Xudot' = %s, m' - Yvdot' = %s, I_z' - "
                        "Nrdot' = %s; README, \"Bad input\")",
                        name, line, field, why, real_g(b1, sy->Mu), real_g(b2, sy->Mvv), real_g(b3, sy->Mrr));
            free(sy);
            return -1;
        }
        free(sy);
    }
    /* a tied term given in the file must agree with its N counterpart's tie (/ x_r'; the rudder
       term's (1 + a_H) / (x_r' + a_H x_H')) */
    for (k = 0; k < vmm_model_nterms(model, VMM_DOF_Y); k++) {
        if (vmm_model_flags(model, VMM_DOF_Y)[k] != VMM_TERM_TIED || !seen[VMM_DOF_Y][k]) continue;
        if (!agrees(given[VMM_DOF_Y][k], (double)vmm_model_coef_c(model, VMM_DOF_Y)[k])) {
            char nm[VMM_NAME_MAX + 1], nn[VMM_NAME_MAX + 1], b1[32], b2[32];
            vmm_model_term_name(nm, sizeof nm, model, VMM_DOF_Y, k);
            vmm_model_term_name(nn, sizeof nn, model, VMM_DOF_N, k);
            return vmm_err_set(err,
                               "%s:%zu: field '%s': tied term: the file gives %s but %s %s = %s; "
                               "remove the line or make it agree",
                               name, seen[VMM_DOF_Y][k], nm, vmm_shortest_g(b1, given[VMM_DOF_Y][k]), nn,
                               vmm_monomial_is_rudder(&vmm_model_terms(model, VMM_DOF_Y)[k].e)
                                   ? "(1 + a_H) / (x_r' + a_H x_H')"
                                   : "/ x_r'",
                               vmm_shortest_g(b2, (double)vmm_model_coef_c(model, VMM_DOF_Y)[k]));
        }
    }
    return 0;
}

int vmm_params_read(vmm_model *model, const vmm_ship *ship, const char *path, vmm_err *err)
{
    char *text;
    size_t len;
    int rc;
    if (vmm_read_file(&text, &len, path, err)) return -1;
    rc = vmm_params_parse(model, ship, text, len, path, err);
    free(text);
    return rc;
}

int vmm_params_fprint(FILE *f, const vmm_model *model)
{
    int d, i;
    size_t k;
    char nm[VMM_NAME_MAX + 1], b1[32];
    fprintf(f, "model %s\n", vmm_model_kind_name(model->kind));
    if (!model->tie_rudder) fprintf(f, "ties none\n");
    if (model->rudder_delay != 0)
        fprintf(f, "rudder_delay %s\n", vmm_shortest_g(b1, (double)model->rudder_delay));
    if (model->kind == VMM_CUSTOM) {
        /* the terms in evaluation order: X, then each Y/N monomial's present names */
        size_t col = 0;
        fprintf(f, "# terms, in evaluation order (the values below; absent ones are not terms)\n");
        for (d = 0; d < 2; d++) {
            size_t nt = vmm_model_nterms(model, d ? VMM_DOF_Y : VMM_DOF_X);
            for (k = 0; k < nt; k++) {
                int e;
                for (e = d ? 1 : 0; e <= (d ? 2 : 0); e++) {
                    if (vmm_model_flags_c(model, (vmm_dof)e)[k] == VMM_TERM_ABSENT) continue;
                    if (vmm_model_term_name(nm, sizeof nm, model, (vmm_dof)e, k) != VMM_OK) return -1;
                    if (col && col + strlen(nm) + 1 > 100) {
                        fprintf(f, "\n");
                        col = 0;
                    }
                    col += (size_t)fprintf(f, "%s %s", col ? "" : "terms", nm);
                }
            }
            if (col) fprintf(f, "\n");
            col = 0;
        }
    }
    fprintf(f, "# added masses (prime)\n");
    for (i = 0; i < 5; i++)
        fprintf(f, "%-14s %s\n", added_names[i],
                vmm_shortest_g(b1, (double)*added_ptr((vmm_model *)model, i)));
    for (d = 0; d < 3; d++) {
        const vmm_real *c = vmm_model_coef_c(model, (vmm_dof)d);
        const vmm_real *se = vmm_model_se((vmm_model *)model, (vmm_dof)d);
        const unsigned char *fl = vmm_model_flags((vmm_model *)model, (vmm_dof)d);
        fprintf(f, "# %c terms: name value [se]\n", "XYN"[d]);
        for (k = 0; k < vmm_model_nterms(model, (vmm_dof)d); k++) {
            if (fl[k] == VMM_TERM_ABSENT) continue;
            if (vmm_model_term_name(nm, sizeof nm, model, (vmm_dof)d, k) != VMM_OK) return -1;
            {
                char line[160], b2[32];
                size_t len;
                int tagged = fl[k] == VMM_TERM_FIXED || fl[k] == VMM_TERM_TIED;
                snprintf(line, sizeof line, "%-14s %-23s %-23s", nm, vmm_shortest_g(b1, (double)c[k]),
                         se[k] != 0 ? vmm_shortest_g(b2, (double)se[k]) : "");
                len = strlen(line);
                while (len > 0 && line[len - 1] == ' ') line[--len] = '\0';
                if (!tagged) fprintf(f, "%s\n", line);
                else if (fl[k] == VMM_TERM_FIXED) fprintf(f, "%-62s # fixed\n", line);
                else {
                    char nn[VMM_NAME_MAX + 1];
                    vmm_model_term_name(nn, sizeof nn, model, VMM_DOF_N, k);
                    if (vmm_monomial_is_rudder(&model->tYN[k].e))
                        fprintf(f, "%-62s # tied = %s (1 + a_H) / (x_r' + a_H x_H')\n", line, nn);
                    else fprintf(f, "%-62s # tied = %s / x_r'\n", line, nn);
                }
            }
        }
    }
    return ferror(f) ? -1 : 0;
}

int vmm_provenance_fprint(FILE *f, const vmm_provenance *prov)
{
    char date[32] = "unknown";
    const char *sde = getenv("SOURCE_DATE_EPOCH");
    time_t now = sde && *sde ? (time_t)strtoll(sde, NULL, 10) : time(NULL);
    struct tm tm;
    size_t i;
    if (gmtime_r(&now, &tm)) strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", &tm);
    fprintf(f, "# vmm %s\n# date: %s\n", prov->version ? prov->version : VMM_VERSION_STRING, date);
    if (prov->ship) fprintf(f, "# ship: %s\n", prov->ship);
    if (prov->nruns) {
        fprintf(f, "# runs:");
        for (i = 0; i < prov->nruns; i++) fprintf(f, " %s", prov->runs[i]);
        fprintf(f, "\n");
    }
    if (prov->procedure) fprintf(f, "# procedure: %s\n", prov->procedure);
    fprintf(f, "# thrust: %s\n", prov->thrust == VMM_THRUST_FROM_REV ? "from-rev" : "given");
    return ferror(f) ? -1 : 0;
}

int vmm_params_thrust_provenance(const char *path)
{
    char *text = NULL, *p;
    size_t len;
    int mode = -1;
    vmm_err err;
    if (vmm_read_file(&text, &len, path, &err)) return -1;
    for (p = text; p && *p; p = strchr(p, '\n') ? strchr(p, '\n') + 1 : NULL) {
        if (!strncmp(p, "# thrust: from-rev", 18)) mode = 1;
        else if (!strncmp(p, "# thrust: given", 15)) mode = 0;
    }
    free(text);
    return mode;
}

int vmm_params_write(const vmm_model *model, const char *path, vmm_err *err)
{
    return vmm_params_write_prov(model, NULL, path, err);
}

int vmm_params_write_prov(const vmm_model *model, const vmm_provenance *prov, const char *path, vmm_err *err)
{
    vmm_ofile o;
    if (!model || !path) return vmm_err_set(err, "%s: nothing to write", path ? path : "<null>");
    if (vmm_ofile_open(&o, path, err)) return -1;
    if ((prov && vmm_provenance_fprint(o.f, prov)) || vmm_params_fprint(o.f, model)) {
        int regular = !o.is_stdout && !o.is_direct; /* a device or FIFO was written in place */
        vmm_ofile_discard(&o);
        return vmm_err_set(err, "%s: write error%s", path,
                           regular ? " (the previous file, if any, is unchanged)" : "");
    }
    return vmm_ofile_commit(&o, err);
}
