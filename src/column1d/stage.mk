# Rules of the column1d stage (included at the end of the Makefile).
#
# figures: the space-time maps of eps_s of the vibrated (Fig. S5) and pulsed
#   (Fig. S6) columns, three frictional models side by side, and dp(U) of the
#   U_mf procedure: figures/column1d-vibrated.png, column1d-pulsed.png,
#   column1d-umf.png, and the speed-accuracy trade-off of vibrated-srivastava
#   over two cycles, figures/column1d-tradeoff.png (about a minute in all).
# bench: two vibration cycles of vibrated-proposed at N = 200, rtol 1e-6,
#   5 runs, median wall time into $(BUILD)/bench/column1d.txt (limit 2 s).
C1D_RUNS := $(BUILD)/column1d-figures
C1D_MODELS := schaeffer srivastava proposed

FIGURE_TARGETS += figures-column1d
.PHONY: figures-column1d
figures-column1d: $(VFB)
	@mkdir -p figures $(C1D_RUNS)
	@for kind in vibrated pulsed; do for m in $(C1D_MODELS); do \
	  echo "column1d: $$kind-$$m"; \
	  $(VFB) run --force models/column1d/$$kind-$$m.scene --out $(C1D_RUNS)/$$kind-$$m --quiet || exit 1; \
	done; \
	$(VFB) column1d-compare $(foreach m,$(C1D_MODELS),$(C1D_RUNS)/$$kind-$(m)) \
	  --out figures --name column1d-$$kind || exit 1; done
	$(VFB) run --force models/column1d/umf.scene --out $(C1D_RUNS)/umf --quiet
	cp $(C1D_RUNS)/umf/umf.png figures/column1d-umf.png
	cp $(C1D_RUNS)/umf/umf.dat figures/column1d-umf.dat
	sed 's/umf\.png/column1d-umf.png/; s/umf\.dat/column1d-umf.dat/' $(C1D_RUNS)/umf/umf.gp > figures/column1d-umf.gp
	$(VFB) tradeoff models/column1d/vibrated-srivastava.scene --set run.t_end=0.4 --out figures

BENCH_TARGETS += bench-column1d
.PHONY: bench-column1d
bench-column1d: $(VFB)
	@bash src/column1d/bench.sh $(VFB) $(BUILD)/bench
