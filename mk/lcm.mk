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
