# mk/demo.mk -- `make demo`: the main job. Identify the MAVMM from the zigzag and
# pull-out runs of the synthetic wPCC campaign data/wpcc_sim (made by `make data` from the
# sec. 14 truth model): the method's two passes (EKF + RTS, inverse dynamics, least squares)
# refined by the output-error method (--output-error). Print the identified coefficients next
# to the truth, then predict the
# 35 deg turning circle with the identified model and print its advance and tactical diameter
# next to those of the truth run (data/wpcc_sim/turning_35.csv was simulated with the truth
# model, so its metrics are the truth model's prediction), and a Monte Carlo spread.
.PHONY: demo
DEMO_SHIP := data/wpcc.ship
DEMO_PARAMS := data/wpcc_mavmm.params
DEMO_RUNS = $(WPCC_SIM)/zigzag_10_10.csv $(WPCC_SIM)/zigzag_-10_10.csv $(WPCC_SIM)/zigzag_20_20.csv \
             $(WPCC_SIM)/zigzag_-20_20.csv $(WPCC_SIM)/pullout_20.csv
demo: $(BUILD)/vmm data
	@mkdir -p $(BUILD)/demo
	@echo "== vmm identify --model mavmm --output-error: 4 zigzags + pull-out of data/wpcc_sim (100 Hz, noisy positions)"
	@$(BUILD)/vmm identify --ship $(DEMO_SHIP) --model mavmm --output-error $(DEMO_RUNS) \
	    --out $(BUILD)/demo/wpcc_sim.params > $(BUILD)/demo/identify.txt
	@grep '^#' $(BUILD)/demo/identify.txt
	@echo "== identified coefficients next to the truth (x1000)"
	@awk 'FNR == 1 { f++ } /^#/ || /^model/ || NF < 2 { next } \
	    f == 1 { t[$$1] = $$2 } f == 2 { e[$$1] = $$2; o[++n] = $$1 } \
	    END { printf "%-14s %11s %11s %9s\n", "name", "truth", "identified", "diff %"; \
	      for (i = 1; i <= n; i++) { k = o[i]; if (k ~ /dot$$/) continue; \
	        d = (t[k] != 0) ? sprintf("%+8.2f", 100 * (e[k] - t[k]) / t[k]) : "       -"; \
	        printf "%-14s %11.4f %11.4f %9s\n", k, 1000 * t[k], 1000 * e[k], d } }' \
	    $(DEMO_PARAMS) $(BUILD)/demo/wpcc_sim.params
	@$(BUILD)/vmm predict --ship $(DEMO_SHIP) --params $(DEMO_PARAMS) --manoeuvre turning:35 > $(BUILD)/demo/truth.txt
	@$(BUILD)/vmm predict --ship $(DEMO_SHIP) --params $(BUILD)/demo/wpcc_sim.params --manoeuvre turning:35 \
	    > $(BUILD)/demo/predicted.txt
	@echo "== 35 deg turning circle: predicted by the identified model vs the truth run [m]"
	@awk 'FNR == 1 { f++ } f == 1 { t[$$1] = $$2 } f == 2 { p[$$1] = $$2 } \
	    END { printf "%-18s %10s %10s %8s\n", "metric", "truth", "predicted", "diff %"; \
	      split("advance transfer tactical_diameter", m, " "); \
	      for (i = 1; i <= 3; i++) printf "%-18s %10.4f %10.4f %+8.3f\n", m[i], t[m[i]], p[m[i]], \
	        100 * (p[m[i]] - t[m[i]]) / t[m[i]]; \
	      printf "%-18s %10s %10s\n", "imo", t["imo"], p["imo"] }' \
	    $(BUILD)/demo/truth.txt $(BUILD)/demo/predicted.txt
	@echo "== Monte Carlo: 200 draws from the coefficient covariance (wpcc_sim.params.cov; vmm predict --monte-carlo 200 --seed 1)"
	@$(BUILD)/vmm predict --ship $(DEMO_SHIP) --params $(BUILD)/demo/wpcc_sim.params --manoeuvre turning:35 \
	    --monte-carlo 200 --seed 1 | grep -E '^(advance|tactical)'
	@echo "== parameter file: $(BUILD)/demo/wpcc_sim.params (coefficient table: $(BUILD)/demo/identify.txt)"
	@echo "== the headline quantities: with the output-error refinement, and the method's regression alone (no --output-error)"
	@$(BUILD)/vmm identify --ship $(DEMO_SHIP) --model mavmm $(DEMO_RUNS) \
	    --out $(BUILD)/demo/wpcc_sim_regression.params > $(BUILD)/demo/identify_regression.txt
	@awk 'FNR == 1 { f++ } /^#/ || /^model/ || NF < 2 { next } f == 1 { t[$$1] = $$2 } f == 2 { e[$$1] = $$2 } \
	    f == 3 { g[$$1] = $$2 } \
	    END { printf "%-14s %11s %11s %9s %11s %9s\n", "quantity", "truth", "refined", "diff %", "regression", "diff %"; \
	      n = split("Xu+Xuu Yr+Yur Nr+Nur Xvr Yv Nv Ndelta", q, " "); \
	      for (i = 1; i <= n; i++) { m = split(q[i], k, "+"); a = t[k[1]]; b = e[k[1]]; c = g[k[1]]; \
	        if (m == 2) { a += t[k[2]]; b += e[k[2]]; c += g[k[2]] } \
	        printf "%-14s %11.4f %11.4f %+9.2f %11.4f %+9.2f\n", q[i], 1000 * a, 1000 * b, 100 * (b - a) / a, \
	          1000 * c, 100 * (c - a) / a } }' \
	    $(DEMO_PARAMS) $(BUILD)/demo/wpcc_sim.params $(BUILD)/demo/wpcc_sim_regression.params
