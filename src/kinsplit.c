/* src/kinsplit.c -- the split-sample noise compensation of the measurement-driven adaptation
 * (vmm/kinsplit.h): two half-rate kinematic estimators and the half-difference of their block
 * samples in the adaptation's N equation. */
#include "vmm/kinsplit.h"

vmm_status vmm_kinsplit_init(vmm_kinsplit *ks, const vmm_kinfilt_opts *opts)
{
    int h;
    vmm_status st;
    if (!ks) return VMM_EINVAL;
    for (h = 0; h < 2; h++) {
        st = vmm_kinfilt_init(&ks->half[h], opts);
        if (st != VMM_OK) return st;
        (void)vmm_adapt_block_init(&ks->blk[h]);
    }
    ks->n = ks->n_paired = ks->n_unpaired = 0;
    return VMM_OK;
}

/* Whether two estimators keep the same time line: the same lag (the smoothed state's time) and
   the same gap_max (the restarts). */
static int same_timing(const vmm_kinfilt_opts *a, const vmm_kinfilt_opts *b)
{
    return a->lag == b->lag && a->gap_max == b->gap_max;
}

/* Whether half block b is at the same point as the full-rate block f. */
static int aligned(const vmm_adapt_block *b, const vmm_adapt_block *f)
{
    return b->bn == f->bn && (f->bn == 0 || b->bt0 == f->bt0);
}

vmm_status vmm_kinsplit_adapt_push(vmm_adapt *ad, vmm_kinfilt *kf, vmm_kinsplit *ks, vmm_real t,
                                   const vmm_real *z, const vmm_controls *c)
{
    vmm_real zn[VMM_KINFILT_NZ], ts, x[VMM_NX], th[2], xh[2][VMM_NX];
    vmm_real dfeat[3][VMM_MAX_TERMS], dlab[3][VMM_LSQ_MAX_LABELS];
    vmm_controls cs, ch[2];
    int ready[2], pre, paired = 0, started, h;
    size_t i, j, n0;
    unsigned long r0;
    vmm_status st;
    if (!ad || !kf || !ks || !z || !c) return VMM_EINVAL;
    if (!same_timing(&kf->opts, &ks->half[0].opts)) return VMM_EINVAL;
    ad->blk.formed = 0;
    n0 = kf->n;
    r0 = kf->n_restart;
    st = vmm_kinfilt_step(kf, t, z, c);
    if (st != VMM_OK) return st;
    /* this measurement (re)started the full-rate estimator (with lag 0 its ring holds one entry
       all along: its size alone does not tell) */
    started = kf->n == 1 && (n0 == 0 || kf->n_restart != r0);
    for (i = 0; i < VMM_KINFILT_NZ; i++) zn[i] = (vmm_real)NAN;
    /* the measurement to one half, the other predicts; both take it when the full-rate estimator
       has just (re)started, so that the three start together */
    for (h = 0; h < 2; h++) {
        const int mine = started || (ks->n % 2) == (unsigned long)h;
        (void)vmm_kinfilt_step(&ks->half[h], t, mine ? z : zn, c);
        ready[h] =
            ks->half[h].ready && vmm_kinfilt_smoothed(&th[h], xh[h], NULL, &ch[h], &ks->half[h]) == VMM_OK;
    }
    ks->n++;
    if (!kf->ready) return VMM_OK;
    st = vmm_kinfilt_smoothed(&ts, x, NULL, &cs, kf);
    if (st != VMM_OK) return st;
    /* the halves' blocks, integrated alongside the full-rate one when at the same point */
    pre = 1;
    for (h = 0; h < 2; h++) {
        pre = pre && ready[h] && th[h] == ts && aligned(&ks->blk[h], &ad->blk);
        if (ready[h]) (void)vmm_adapt_block_push(&ks->blk[h], ad, th[h], xh[h], &ch[h]);
    }
    if (pre && ks->blk[0].formed && ks->blk[1].formed && ks->blk[0].sdt == ks->blk[1].sdt) {
        int d;
        for (d = 0; d < 3; d++) {
            for (j = 0; j < VMM_MAX_TERMS; j++) dfeat[d][j] = VMM_R(0.0);
            for (j = 0; j < VMM_LSQ_MAX_LABELS; j++) dlab[d][j] = VMM_R(0.0);
        }
        for (j = 0; j < ad->nfree[VMM_DOF_N]; j++)
            dfeat[VMM_DOF_N][j] =
                VMM_R(0.5) * (ks->blk[0].sfeat[VMM_DOF_N][j] - ks->blk[1].sfeat[VMM_DOF_N][j]);
        dlab[VMM_DOF_N][0] = VMM_R(0.5) * (ks->blk[0].slab[VMM_DOF_N][0] - ks->blk[1].slab[VMM_DOF_N][0]);
        paired = 1;
    }
    st = vmm_adapt_push_split(ad, ts, x, &cs, paired ? (const vmm_real(*)[VMM_MAX_TERMS])dfeat : NULL,
                              paired ? (const vmm_real(*)[VMM_LSQ_MAX_LABELS])dlab : NULL);
    if (ad->blk.formed) {
        if (paired) ks->n_paired++;
        else ks->n_unpaired++;
    }
    /* a full-rate block that has just started takes the halves with it */
    if (ad->blk.bn == 1)
        for (h = 0; h < 2; h++)
            if (ready[h] && th[h] == ts && !aligned(&ks->blk[h], &ad->blk)) {
                (void)vmm_adapt_block_init(&ks->blk[h]);
                (void)vmm_adapt_block_push(&ks->blk[h], ad, th[h], xh[h], &ch[h]);
            }
    return st;
}
