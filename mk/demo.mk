# mk/demo.mk -- `make demo`: the main job on the data in data/ (for now): predict the synthetic
# wPCC's 35 deg turning circle and 20/20 zigzag from data/wpcc.ship + data/wpcc_mavmm.params,
# print the metrics with the IMO verdict, and write both tracks to build/demo/.
.PHONY: demo
DEMO_SHIP := data/wpcc.ship
DEMO_PARAMS := data/wpcc_mavmm.params
demo: $(BUILD)/vmm
	@mkdir -p $(BUILD)/demo
	@echo "== wPCC 35 deg turning circle (vmm predict --manoeuvre turning:35)"
	@$(BUILD)/vmm predict --ship $(DEMO_SHIP) --params $(DEMO_PARAMS) --manoeuvre turning:35
	@echo "== wPCC 20/20 zigzag (vmm predict --manoeuvre zigzag:20/20)"
	@$(BUILD)/vmm predict --ship $(DEMO_SHIP) --params $(DEMO_PARAMS) --manoeuvre zigzag:20/20
	@$(BUILD)/vmm simulate --ship $(DEMO_SHIP) --params $(DEMO_PARAMS) --manoeuvre turning:35 \
	    --out $(BUILD)/demo/wpcc_turning35.csv
	@$(BUILD)/vmm simulate --ship $(DEMO_SHIP) --params $(DEMO_PARAMS) --manoeuvre zigzag:20/20 \
	    --out $(BUILD)/demo/wpcc_zigzag20.csv
	@echo "== tracks written: $(BUILD)/demo/wpcc_turning35.csv $(BUILD)/demo/wpcc_zigzag20.csv"
