# mk/lcm.mk -- LCM message types (lcm_types/*.lcm, package vmm).
# lcm-gen emits C into $(BUILD)/gen at build time; the generated code is compiled under its own
# relaxed flags (it is not C99-pedantic clean) and added to libvmm_host.a. Host sources see
# the headers through -I$(BUILD)/gen (CFLAGS_HOST) and are ordered after the stamp.
.DEFAULT_GOAL := all
LCM_TYPES := $(sort $(wildcard lcm_types/*.lcm))
LCM_GEN_DIR := $(BUILD)/gen
LCM_GEN_C := $(patsubst lcm_types/%.lcm,$(LCM_GEN_DIR)/vmm_%.c,$(LCM_TYPES))
LCM_GEN_OBJ := $(patsubst $(LCM_GEN_DIR)/%.c,$(BUILD)/gen/obj/%.o,$(LCM_GEN_C))
LCM_GEN_STAMP := $(LCM_GEN_DIR)/.stamp
CFLAGS_LCMGEN = -std=gnu99 -Wall -Wno-unused-parameter -Wno-unused-function $(OPT) $(SANFLAGS) \
                -I$(LCM_GEN_DIR) $(EXTRA_CFLAGS)

HOST_GEN_DEPS += $(LCM_GEN_STAMP)
HOST_EXTRA_OBJ += $(LCM_GEN_OBJ)

$(LCM_GEN_STAMP): $(LCM_TYPES)
	@mkdir -p $(LCM_GEN_DIR)
	lcm-gen -c --c-cpath $(LCM_GEN_DIR) --c-hpath $(LCM_GEN_DIR) $(LCM_TYPES)
	@touch $@

$(LCM_GEN_C): $(LCM_GEN_STAMP)

$(BUILD)/gen/obj/%.o: $(LCM_GEN_DIR)/%.c $(LCM_GEN_STAMP)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_LCMGEN) -c $< -o $@

# the libFuzzer target of the core decoders (tests/fuzz/fuzz_lcm.c; mk/fuzz.mk builds it)
FUZZ_ARGS_lcm := -max_len=4096

# Without the libFuzzer runtime (libclang-rt-14-dev) the target still runs in `make check`:
# gcc ASan+UBSan with tests/fuzz/mutate_main.c over the seeds in tests/fuzz/corpus_lcm and
# 20000 mutations of each.
LCM_MUTATE := build/fuzz/mutate_lcm
$(LCM_MUTATE): tests/fuzz/fuzz_lcm.c tests/fuzz/mutate_main.c src/lcm_codec.c
	@mkdir -p $(@D)
	@$(call mkdep,$(CC) -std=c99 -Iinclude,tests/fuzz/fuzz_lcm.c tests/fuzz/mutate_main.c src/lcm_codec.c)
	$(CC) -std=c99 -g -O1 -fsanitize=address,undefined -fno-sanitize-recover=all -Iinclude \
	    -o $@ tests/fuzz/fuzz_lcm.c tests/fuzz/mutate_main.c src/lcm_codec.c
.PHONY: fuzz-lcm-mutate
fuzz-lcm-mutate: $(LCM_MUTATE)
	@$(LCM_MUTATE) -n 20000 tests/fuzz/corpus_lcm/*
CHECK_EXTRA += fuzz-lcm-mutate

# the same gcc stand-in for the LCM log reader and the bridge's message path
LCM_MUTATE_HOST := build/fuzz/mutate_lcmlog build/fuzz/mutate_bridge
build/fuzz/mutate_lcmlog: tests/fuzz/fuzz_lcmlog.c tests/fuzz/mutate_main.c src/host/lcmlog.c src/host/err.c
	@mkdir -p $(@D)
	@$(call mkdep,$(CC) -std=c99 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -Iinclude,$(filter %.c,$^))
	$(CC) -std=c99 -g -O1 -fsanitize=address,undefined -fno-sanitize-recover=all \
	    -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -Iinclude -o $@ $(filter %.c,$^)
build/fuzz/mutate_bridge: tests/fuzz/fuzz_bridge.c tests/fuzz/mutate_main.c $(CORE_SRC) $(HOST_SRC) | $(HOST_GEN_DEPS)
	@mkdir -p $(@D)
	@$(call mkdep,$(CC) -std=c99 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -Iinclude -I/usr/include/suitesparse -I$(BUILD)/gen,$(filter %.c,$^))
	$(CC) -std=c99 -g -O1 -fsanitize=address,undefined -fno-sanitize-recover=all \
	    -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -Iinclude -I/usr/include/suitesparse \
	    -o $@ tests/fuzz/fuzz_bridge.c tests/fuzz/mutate_main.c $(CORE_SRC) $(HOST_SRC) -lm $(LDLIBS_HOST)
.PHONY: fuzz-lcmlog-mutate fuzz-bridge-mutate
fuzz-lcmlog-mutate: build/fuzz/mutate_lcmlog
	@build/fuzz/mutate_lcmlog -n 20000 tests/fuzz/corpus_lcmlog/*
fuzz-bridge-mutate: build/fuzz/mutate_bridge
	@build/fuzz/mutate_bridge -n 2000 tests/fuzz/corpus_bridge/*
CHECK_EXTRA += fuzz-lcmlog-mutate fuzz-bridge-mutate
