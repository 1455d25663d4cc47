/*
 * fixlag.c -- the fixed-lag RTS window of vmm/fixlag.h: a ring of filtered samples with their
 * successors' predictions and the smoother gains, smoothed by backward passes of
 * vmm_rts_apply (the second half of vmm_rts_step, so the same arithmetic as the full smoother).
 */
#include "vmm/fixlag.h"
#include "vmm/rts.h"
#include "linalg_inline.h"

#define NX VMM_NX

static vmm_fixlag_slot *slot_at(const vmm_fixlag *fl, size_t i)
{
    return fl->slot + (fl->head + i) % fl->cap;
}

vmm_status vmm_fixlag_init(vmm_fixlag *fl, vmm_fixlag_slot *slots, size_t cap)
{
    if (!fl || !slots || cap < 1) return VMM_EINVAL;
    fl->slot = slots;
    fl->cap = cap;
    fl->head = 0;
    fl->n = 0;
    return VMM_OK;
}

vmm_status vmm_fixlag_move(vmm_fixlag *fl, vmm_fixlag_slot *slots, size_t cap)
{
    size_t i;
    if (!fl || !slots || cap < 1) return VMM_EINVAL;
    if (cap < fl->n) return VMM_ERANGE;
    for (i = 0; i < fl->n; i++) slots[i] = *slot_at(fl, i);
    fl->slot = slots;
    fl->cap = cap;
    fl->head = 0;
    return VMM_OK;
}

vmm_status vmm_fixlag_push(vmm_fixlag *fl, const vmm_real *xf, const vmm_real *Pf, const vmm_real *xp,
                           const vmm_real *Pp, const vmm_real *A)
{
    vmm_fixlag_slot *s;
    size_t i;
    if (!fl || !xf || !Pf) return VMM_EINVAL;
    if (fl->n == fl->cap) return VMM_EBUFFER;
    if (!vmm_all_finite_(xf, NX) || !vmm_all_finite_(Pf, NX * NX)) return VMM_ENONFINITE;
    if (fl->n > 0) {
        vmm_fixlag_slot *prev = slot_at(fl, fl->n - 1);
        vmm_real Gt[NX * NX];
        vmm_status st;
        if (!xp || !Pp || !A) return VMM_EINVAL;
        if (!vmm_all_finite_(xp, NX) || !vmm_all_finite_(Pp, NX * NX) || !vmm_all_finite_(A, NX * NX))
            return VMM_ENONFINITE;
        st = vmm_rts_gain(Gt, prev->Pf, Pp, A);
        if (st != VMM_OK) return st;
        for (i = 0; i < NX * NX; i++) {
            prev->Gt[i] = Gt[i];
            prev->Pp[i] = Pp[i];
        }
        for (i = 0; i < NX; i++) prev->xp[i] = xp[i];
    }
    s = slot_at(fl, fl->n);
    for (i = 0; i < NX; i++) s->xf[i] = xf[i];
    for (i = 0; i < NX * NX; i++) s->Pf[i] = Pf[i];
    fl->n++;
    return VMM_OK;
}

vmm_status vmm_fixlag_smooth(const vmm_fixlag *fl, vmm_real *xs, vmm_real *Ps, size_t i)
{
    vmm_real xa[NX], Pa[NX * NX];
    const vmm_fixlag_slot *s;
    size_t j, q;
    if (!fl || !xs || !Ps || i >= fl->n) return VMM_EINVAL;
    s = slot_at(fl, fl->n - 1);
    for (q = 0; q < NX; q++) xa[q] = s->xf[q];
    for (q = 0; q < NX * NX; q++) Pa[q] = s->Pf[q];
    for (j = fl->n - 1; j-- > i;) {
        vmm_status st;
        s = slot_at(fl, j);
        st = vmm_rts_apply(xa, Pa, s->Gt, s->xf, s->Pf, s->xp, s->Pp, xa, Pa);
        if (st != VMM_OK) return st;
    }
    for (q = 0; q < NX; q++) xs[q] = xa[q];
    for (q = 0; q < NX * NX; q++) Ps[q] = Pa[q];
    return VMM_OK;
}

vmm_status vmm_fixlag_finish(vmm_fixlag *fl, size_t *i_fail)
{
    size_t j;
    if (!fl) return VMM_EINVAL;
    for (j = fl->n; j-- > 1;) {
        vmm_fixlag_slot *s = slot_at(fl, j - 1);
        const vmm_fixlag_slot *s1 = slot_at(fl, j);
        vmm_status st = vmm_rts_apply(s->xf, s->Pf, s->Gt, s->xf, s->Pf, s->xp, s->Pp, s1->xf, s1->Pf);
        if (st != VMM_OK) {
            if (i_fail) *i_fail = j - 1;
            return st;
        }
    }
    return VMM_OK;
}

const vmm_fixlag_slot *vmm_fixlag_at(const vmm_fixlag *fl, size_t i)
{
    return fl && i < fl->n ? slot_at(fl, i) : NULL;
}

vmm_status vmm_fixlag_pop(vmm_fixlag *fl)
{
    if (!fl || fl->n == 0) return VMM_EINVAL;
    fl->head = (fl->head + 1) % fl->cap;
    fl->n--;
    return VMM_OK;
}
