# scripts/m4-cycles.awk -- executed-instruction and estimated Cortex-M4F cycle counts from a
# qemu-arm instruction trace (qemu-arm -singlestep -d nochain,exec: one "Trace" line per
# executed instruction, the guest PC second in the brackets).
#
#   awk -f scripts/m4-cycles.awk DISASM TRACE      (DISASM: arm-none-eabi-objdump -d of the ELF)
# prints "instructions N cycles C".
#
# Cycle model (Cortex-M4 TRM r0p1, table 3-1 and the FPU instruction table), zero-wait-state
# memory, no credit for pipelined neighbouring loads/stores (so the estimate leans high):
#   data processing, MUL, IT, VADD/VSUB/VMUL/VNEG/VABS/VCMP/VCVT/VMOV/VMRS .F32   1
#   MLA MLS, LDR*/STR* single, VLDR VSTR, VMOV of two core registers             2
#   LDRD STRD                                                                       3
#   VMLA VMLS VNMLA VNMLS VFMA VFMS VFNMA VFNMS                                     3
#   LDM STM PUSH POP VLDM VSTM VPUSH VPOP                                          1 + registers
#   SDIV UDIV                                                                       7 (2..12)
#   VDIV.F32 VSQRT.F32                                                              14
#   any taken branch (the next PC is not the next instruction)                     + P = 2
function nregs(ops,    s, n, i, parts, a, b, m) {
    s = ops; sub(/^[^{]*\{/, "", s); sub(/\}.*$/, "", s)
    n = split(s, parts, /, */); m = 0
    for (i = 1; i <= n; i++) {
        if (parts[i] ~ /-/) {
            split(parts[i], a, "-"); b = a[2]; gsub(/[^0-9]/, "", b); gsub(/[^0-9]/, "", a[1])
            m += b - a[1] + 1
        } else m++
    }
    if (ops ~ /(^| )d[0-9]/ || ops ~ /\{d/) m *= 2    # double registers move two words
    return m
}
function cost(mn, ops) {
    sub(/\.(w|n)$/, "", mn); sub(/\.(w|n)\./, ".", mn)
    if (mn ~ /^v(div|sqrt)/) return 14
    if (mn ~ /^v(n?ml[as]|f?n?fm[as])/) return 3
    if (mn ~ /^v(ldm|stm|push|pop)/) return 1 + nregs(ops)
    if (mn ~ /^v(ldr|str)/) return 2
    if (mn ~ /^vmov/ && gsub(/(^|[ ,])(r[0-9]+|ip|lr|fp|sl|sb)/, "&", ops) >= 2) return 2
    if (mn ~ /^v/) return 1
    if (mn ~ /^(ldm|stm|push|pop)/) return 1 + nregs(ops)
    if (mn ~ /^(ldrd|strd)/) return 3
    if (mn ~ /^(ldr|str)/) return 2
    if (mn ~ /^ml[as]/) return 2
    if (mn ~ /^[su]div/) return 7
    return 1
}
FNR == NR {
    if ($0 !~ /^ *[0-9a-f]+:\t/) next
    n = split($0, f, "\t")
    addr = f[1]; gsub(/[ :]/, "", addr)
    raw = f[2]; gsub(/ +$/, "", raw)
    size = (raw ~ / /) ? 4 : (length(raw) == 8 ? 4 : 2)
    cy[addr] = cost(f[3], n >= 4 ? f[4] : "")
    nxt[addr] = sprintf("%x", strtonum_hex(addr) + size)
    next
}
/^Trace/ {
    s = $0; sub(/^[^\/]*\//, "", s); sub(/\/.*$/, "", s)
    sub(/^0+/, "", s); pc = s
    if (have) {
        cycles += cy[prev]
        if (pc != nxt[prev]) cycles += 2
    }
    prev = pc; have = 1; insns++
    if (!(pc in cy)) unknown++
}
END {
    if (have) cycles += cy[prev]
    printf "instructions %d cycles %d unknown %d\n", insns, cycles, unknown
}
function strtonum_hex(h,    i, c, v) {
    v = 0; h = tolower(h)
    for (i = 1; i <= length(h); i++) { c = index("0123456789abcdef", substr(h, i, 1)); v = v * 16 + c - 1 }
    return v
}
