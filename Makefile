# vmm -- plain make. Targets: all (default), check, bench, fuzz, cross, clean.
#   make                 build/libvmm.a (core), build/libvmm_host.a (host), build/vmm
#   make check           every CMocka test, then the suite again under ASan+UBSan, nm check
#   make check REAL=float   the same with the float core (in build/float)
# Extension fragments live in mk/*.mk (LCM bridge, cross build, plots, ...).

REAL ?= double
ifeq ($(REAL),float)
BUILD ?= build/float
REALDEF := -DVMM_REAL_FLOAT
else
BUILD ?= build
REALDEF :=
endif

CC ?= cc
OPT ?= -O2 -g
SAN ?=
ifeq ($(SAN),1)
SANFLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
OPT := -O1 -g
endif

WARN_CORE := -std=c99 -pedantic -Wall -Wextra -Wshadow -Wconversion -Wdouble-promotion -Werror
WARN_HOST := -std=c99 -Wall -Wextra -Wshadow -Wno-format-truncation -Werror
CPPFLAGS_ALL := -Iinclude $(REALDEF)
CFLAGS_CORE = $(WARN_CORE) $(OPT) $(SANFLAGS) $(CPPFLAGS_ALL) $(EXTRA_CFLAGS)
CFLAGS_HOST = $(WARN_HOST) -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE $(OPT) $(SANFLAGS) \
              $(CPPFLAGS_ALL) -I/usr/include/suitesparse -I$(BUILD)/gen $(EXTRA_CFLAGS)
LDLIBS_HOST = -lsundials_cvode -lsundials_nvecserial -lsundials_sunmatrixdense \
              -lsundials_sunlinsoldense -lcholmod -lsuitesparseconfig -llcm -lm $(EXTRA_LDLIBS)

CORE_SRC := $(wildcard src/*.c)
HOST_SRC := $(wildcard src/host/*.c)
TOOL_SRC := $(wildcard tools/*.c)
TEST_SRC := $(wildcard tests/test_*.c)
BENCH_SRC := $(wildcard bench/bench_*.c)

CORE_OBJ := $(patsubst src/%.c,$(BUILD)/core/%.o,$(CORE_SRC))
HOST_OBJ = $(patsubst src/host/%.c,$(BUILD)/host/%.o,$(HOST_SRC)) $(HOST_EXTRA_OBJ)
TOOL_OBJ := $(patsubst tools/%.c,$(BUILD)/tools/%.o,$(TOOL_SRC))
TEST_BIN := $(patsubst tests/%.c,$(BUILD)/tests/%,$(TEST_SRC))
BENCH_BIN := $(patsubst bench/%.c,$(BUILD)/bench/%,$(BENCH_SRC))

# Fragments may append to HOST_EXTRA_OBJ, HOST_GEN_DEPS, CHECK_EXTRA, BENCH_EXTRA.
HOST_EXTRA_OBJ :=
HOST_GEN_DEPS :=
CHECK_EXTRA :=
BENCH_EXTRA :=
-include $(sort $(wildcard mk/*.mk))

.PHONY: all check check-run check-nm check-asan bench fuzz clean
all: $(BUILD)/libvmm.a $(BUILD)/libvmm_host.a $(BUILD)/vmm

$(BUILD)/core/%.o: src/%.c $(wildcard include/vmm/*.h src/*.h)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_CORE) -c $< -o $@

$(BUILD)/host/%.o: src/host/%.c $(wildcard include/vmm/*.h include/vmm/host/*.h) | $(HOST_GEN_DEPS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_HOST) -c $< -o $@

$(BUILD)/tools/%.o: tools/%.c $(wildcard include/vmm/*.h include/vmm/host/*.h tools/*.h) | $(HOST_GEN_DEPS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_HOST) -Itools -c $< -o $@

$(BUILD)/libvmm.a: $(CORE_OBJ)
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

$(BUILD)/libvmm_host.a: $(HOST_OBJ)
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

$(BUILD)/vmm: $(TOOL_OBJ) $(BUILD)/libvmm_host.a $(BUILD)/libvmm.a
	$(CC) $(SANFLAGS) -o $@ $(TOOL_OBJ) $(BUILD)/libvmm_host.a $(BUILD)/libvmm.a $(LDLIBS_HOST)

$(BUILD)/tests/testutil.o: tests/testutil.c tests/testutil.h
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_HOST) -Itests -c $< -o $@

$(BUILD)/tests/test_%: tests/test_%.c $(BUILD)/tests/testutil.o $(BUILD)/libvmm_host.a $(BUILD)/libvmm.a $(wildcard tests/*.h)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_HOST) -Itests -o $@ $< $(BUILD)/tests/testutil.o $(BUILD)/libvmm_host.a \
	    $(BUILD)/libvmm.a -lcmocka $(LDLIBS_HOST)

$(BUILD)/bench/bench_%: bench/bench_%.c $(BUILD)/libvmm_host.a $(BUILD)/libvmm.a
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_HOST) -O2 -o $@ $< $(BUILD)/libvmm_host.a $(BUILD)/libvmm.a $(LDLIBS_HOST)

# ---- tests ----
# check: the suite, the core's no-malloc/no-stdio check, then the suite under ASan+UBSan.
check: all $(TEST_BIN)
	@VMM=$(BUILD)/vmm sh tests/run.sh $(TEST_BIN)
	@$(MAKE) --no-print-directory check-nm
	@if [ "$(SAN)" != 1 ] && [ "$(REAL)" != float ]; then \
	    $(MAKE) --no-print-directory BUILD=build/asan SAN=1 check-run; fi
	@$(MAKE) --no-print-directory $(CHECK_EXTRA)

check-run: all $(TEST_BIN)
	@VMM=$(BUILD)/vmm sh tests/run.sh $(TEST_BIN)

check-nm: $(BUILD)/libvmm.a
	@bad=$$(nm -u $(BUILD)/libvmm.a | awk '{print $$NF}' | \
	  grep -E '^(malloc|calloc|realloc|free|printf|fprintf|sprintf|snprintf|vsnprintf|puts|putchar|fputs|fopen|fclose|fwrite|fread|fgets|perror|exit|abort)$$' | sort -u); \
	if [ -n "$$bad" ]; then echo "check-nm: core references: $$bad" >&2; exit 1; fi; \
	echo "check-nm: build/libvmm.a references no allocation or stdio symbols"

bench: $(BUILD)/vmm $(BENCH_BIN) $(BENCH_EXTRA)
	@for b in $(BENCH_BIN); do $$b || exit 1; done

clean:
	rm -rf build
