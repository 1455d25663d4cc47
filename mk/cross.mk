# mk/cross.mk -- the Cortex-M cross build of the core.
#
#   make cross      build/m4f/libvmm.a (Cortex-M4F, float) and build/m7/libvmm.a (Cortex-M7,
#                   double) with arm-none-eabi-gcc; fails when a core object references the
#                   heap or stdio, or (M4F) software double arithmetic; links the example
#                   firmware (examples/firmware) and prints/keeps build/cross-report.txt.
#   make bench      also prints ekf_step_instructions rts_step_instructions (callgrind, host,
#                   double), core_text_bytes_m4f core_text_bytes_m7 max_stack_bytes.
#
# The cross trees do not depend on REAL/BUILD: build/m4f and build/m7 are always these two.

CROSS ?= arm-none-eabi-
CROSS_CC := $(CROSS)gcc
CROSS_AR := $(CROSS)ar

# -Wframe-larger-than is an error through -Werror in WARN_CORE: no frame above 2 KiB.
CROSS_CFLAGS := $(WARN_CORE) -Os -ffunction-sections -fdata-sections -fstack-usage \
                -Wdouble-promotion -Wframe-larger-than=2048 -Iinclude
CROSS_M4F := -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -DVMM_REAL_FLOAT
CROSS_M7 := -mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard

# Sources to leave out of the M4F archive (built apart as build/m4f/opt/ for their size), e.g.
# M4F_OPTIONAL="src/kinfilt.c src/kinsplit.c"; none by default: the whole core fits its 44 KiB budget, and the
# filter core its 32 KiB (scripts/cross-report.sh).
M4F_OPTIONAL ?=
M4F_SRC := $(filter-out $(M4F_OPTIONAL),$(CORE_SRC))
M4F_OBJ := $(patsubst src/%.c,build/m4f/core/%.o,$(M4F_SRC))
M4F_OPT_OBJ := $(patsubst src/%.c,build/m4f/opt/%.o,$(M4F_OPTIONAL))
M7_OBJ := $(patsubst src/%.c,build/m7/core/%.o,$(CORE_SRC))
build/m4f/core/%.o: src/%.c
	@mkdir -p $(@D)
	$(CROSS_CC) $(CROSS_CFLAGS) $(CROSS_M4F) $(DEPFLAGS) -c $< -o $@

build/m4f/opt/%.o: src/%.c
	@mkdir -p $(@D)
	$(CROSS_CC) $(CROSS_CFLAGS) $(CROSS_M4F) $(DEPFLAGS) -c $< -o $@

build/m7/core/%.o: src/%.c
	@mkdir -p $(@D)
	$(CROSS_CC) $(CROSS_CFLAGS) $(CROSS_M7) $(DEPFLAGS) -c $< -o $@

# The archive is rebuilt when the list of core files changes (a removed src/*.c must not
# linger in it): build/*/objs.list holds the list and is rewritten only when it differs.
build/m4f/objs.list: cross-force
	@mkdir -p $(@D)
	@echo "$(M4F_SRC)" | cmp -s - $@ || echo "$(M4F_SRC)" > $@

build/m7/objs.list: cross-force
	@mkdir -p $(@D)
	@echo "$(CORE_SRC)" | cmp -s - $@ || echo "$(CORE_SRC)" > $@

build/m4f/libvmm.a: $(M4F_OBJ) build/m4f/objs.list
	rm -f $@ && $(CROSS_AR) rcs $@ $(M4F_OBJ)

build/m7/libvmm.a: $(M7_OBJ) build/m7/objs.list
	rm -f $@ && $(CROSS_AR) rcs $@ $(M7_OBJ)

.PHONY: cross-force
cross-force:

# ---- the example firmware (examples/firmware) ----
# firmware.elf: the loop (main.c, wpcc.c) on a bare M4F board (board_m4f.c: SysTick, WFI), own
# start-up and linker script (no heap, see m4f.ld), newlib nano + nosys. It does not run here.
# firmware-qemu.elf: the same loop with board_qemu.c (Linux system calls, 60 simulated seconds,
# checks the estimate against the stub's truth); make cross runs it when qemu-arm exists.
FW_DIR := examples/firmware
FW_COMMON := $(FW_DIR)/main.c $(FW_DIR)/wpcc.c
FW_CFLAGS := $(CROSS_CFLAGS) $(CROSS_M4F) -I$(FW_DIR)
FW_LIBS := -specs=nano.specs -specs=nosys.specs -nostartfiles -Wl,--gc-sections build/m4f/libvmm.a -lm
QEMU_ARM ?= qemu-arm

build/firmware/firmware.elf: $(FW_COMMON) $(FW_DIR)/board_m4f.c $(FW_DIR)/startup_m4f.c $(FW_DIR)/m4f.ld build/m4f/libvmm.a
	@mkdir -p $(@D)
	@$(call mkdep,$(CROSS_CC) $(FW_CFLAGS),$(FW_COMMON) $(FW_DIR)/board_m4f.c $(FW_DIR)/startup_m4f.c)
	$(CROSS_CC) $(FW_CFLAGS) -T $(FW_DIR)/m4f.ld -Wl,-Map=$(@:.elf=.map) -o $@ \
	    $(FW_COMMON) $(FW_DIR)/board_m4f.c $(FW_DIR)/startup_m4f.c $(FW_LIBS)

build/firmware/firmware-qemu.elf: $(FW_COMMON) $(FW_DIR)/board_qemu.c $(FW_DIR)/qemu_sys.c build/m4f/libvmm.a
	@mkdir -p $(@D)
	@$(call mkdep,$(CROSS_CC) $(FW_CFLAGS) -DQSYS_STACK_REPORT,$(FW_COMMON) $(FW_DIR)/board_qemu.c $(FW_DIR)/qemu_sys.c)
	$(CROSS_CC) $(FW_CFLAGS) -DQSYS_STACK_REPORT -o $@ $(FW_COMMON) $(FW_DIR)/board_qemu.c $(FW_DIR)/qemu_sys.c $(FW_LIBS)

# The qemu run: -cpu max (an A-profile core in Thumb state runs the M4F code; qemu's M-profile
# user mode does not start), output kept for the report.
build/firmware/qemu-run.txt: build/firmware/firmware-qemu.elf
	@if command -v $(QEMU_ARM) >/dev/null 2>&1; then \
	    $(QEMU_ARM) -cpu max $< > $@.tmp 2>&1; rc=$$?; \
	    if [ $$rc -ne 0 ]; then cat $@.tmp >&2; echo "cross: FAIL firmware-qemu.elf exited $$rc" >&2; rm -f $@.tmp; exit 1; fi; \
	    mv $@.tmp $@; \
	else echo "qemu-arm not installed: firmware-qemu.elf not run" > $@; fi

# ---- instruction counts (make bench) ----
build/bench/cross_steps: bench/cross_steps.c $(FW_DIR)/wpcc.c $(BUILD)/libvmm.a
	@mkdir -p $(@D)
	@$(call mkdep,$(CC) $(WARN_CORE) $(CPPFLAGS_ALL) -I$(FW_DIR),bench/cross_steps.c $(FW_DIR)/wpcc.c)
	$(CC) $(WARN_CORE) -O2 -g $(CPPFLAGS_ALL) -I$(FW_DIR) -o $@ bench/cross_steps.c $(FW_DIR)/wpcc.c \
	    $(BUILD)/libvmm.a -lm

build/firmware/cross_steps-m4f.elf: bench/cross_steps.c $(FW_DIR)/wpcc.c $(FW_DIR)/qemu_sys.c build/m4f/libvmm.a
	@mkdir -p $(@D)
	@$(call mkdep,$(CROSS_CC) $(FW_CFLAGS) -DSTEPS_QEMU,bench/cross_steps.c $(FW_DIR)/wpcc.c $(FW_DIR)/qemu_sys.c)
	$(CROSS_CC) $(FW_CFLAGS) -DSTEPS_QEMU -o $@ bench/cross_steps.c $(FW_DIR)/wpcc.c $(FW_DIR)/qemu_sys.c $(FW_LIBS)

BENCH_EXTRA += bench-cross
.PHONY: bench-cross
bench-cross: cross-build build/bench/cross_steps build/firmware/cross_steps-m4f.elf
	@sh scripts/cross-report.sh build/cross-report.txt > /dev/null
	@sh scripts/bench-cross.sh build/bench/cross_steps build/firmware/cross_steps-m4f.elf

.PHONY: cross cross-libs cross-build
cross-libs: build/m4f/libvmm.a build/m7/libvmm.a
cross-build: build/m4f/libvmm.a build/m7/libvmm.a build/firmware/firmware.elf build/firmware/qemu-run.txt $(M4F_OPT_OBJ)

cross: cross-build
	@sh scripts/cross-report.sh build/cross-report.txt
	@$(if $(M4F_OPT_OBJ),echo "optional on the M4F (not in build/m4f/libvmm.a, not in the budget):" && $(CROSS)size $(M4F_OPT_OBJ),true)
