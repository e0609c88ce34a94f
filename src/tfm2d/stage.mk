# Rules of the tfm2d stage (included at the end of the Makefile).
#   make figures : Figs. S5 and S6 at classroom resolution (the paper's setup
#                  at 4 mm, 10 s per run, six runs, two at a time) and the 4 mm
#                  part of the grid study (figures/tfm2d-fidelity-4mm.*)
#   make bench   : cell-updates/s on the 1 mm Table S4 grid and the 4 mm
#                  classroom scene for 10 s, 1 and 2 threads (medians of 3
#                  runs), and the full 1 mm scene for 10 s on 2 threads (median
#                  of TFM2D_BENCH_FULL = 3 runs; 0 skips them)
#   make paper   : the grid study on 4, 2, 1 mm and the depth axis, its
#                  figures, and the authors' MFiX case (hours)
TFM2D_FIG    := $(BUILD)/tfm2d-figures
# OpenMP environment of the runs: the figures run two scenes at a time on one
# thread each; the paper runs one at a time on both cores, with OpenMP's
# default waiting (spin, then sleep: 1.5x the speed of PASSIVE on 2 threads,
# measured) -- on a machine shared with other work set
# TFM2D_ENV=OMP_WAIT_POLICY=PASSIVE
TFM2D_ENV    ?=
# the program of the benchmarks and the paper runs: the profile-guided build
# (Makefile, make pgo: the same numbers as build/vfb, 10-11 % faster at 1 mm);
# TFM2D_VFB=build/vfb runs them with the plain release build
TFM2D_VFB    ?= $(PGO_VFB)

FIGURE_TARGETS += figures-tfm2d
BENCH_TARGETS  += bench-tfm2d
PAPER_TARGETS  += paper-tfm2d
.PHONY: figures-tfm2d bench-tfm2d paper-tfm2d

# make figures: the six paper scenes at 4 mm for 10 s (two at a time, one
# thread each; a few minutes), analysed (figures/tfm2d-fidelity-4mm.*), and
# Figs. S5 and S6 drawn over the last two periods
figures-tfm2d: $(VFB)
	@mkdir -p figures $(TFM2D_FIG)
	@bash src/tfm2d/fidelity.sh $(VFB) $(TFM2D_FIG) figures "0.004" "" 10 tfm2d-fidelity-4mm
	$(VFB) tfm2d-figure --out figures --name figS5 --t0 9.6 --period 0.2 \
	  $(TFM2D_FIG)/figS5-schaeffer-4mm-D2 $(TFM2D_FIG)/figS5-srivastava-4mm-D2 $(TFM2D_FIG)/figS5-proposed-4mm-D2
	$(VFB) tfm2d-figure --out figures --name figS6 --t0 9.6 --period 0.2 \
	  $(TFM2D_FIG)/figS6-schaeffer-4mm-D2 $(TFM2D_FIG)/figS6-srivastava-4mm-D2 $(TFM2D_FIG)/figS6-proposed-4mm-D2

bench-tfm2d: $(TFM2D_VFB)
	@bash src/tfm2d/bench.sh $(TFM2D_VFB) $(BUILD)/bench

# make paper: the grid study (src/tfm2d/fidelity.sh: the six paper scenes on
# 4, 2 and 1 mm cells and the proposed Fig. S5 at 5 and 10 mm depth on the 2
# mm grid, 10 s each, two runs at a time on one thread each; about 5 hours on
# 2 cores, resumable), figures/tfm2d-fidelity.*, and Figs. S5 and S6 at 2 and
# 1 mm; then the authors' MFiX case over its first vibration cycle
paper-tfm2d: $(TFM2D_VFB)
	@mkdir -p figures $(BUILD)/tfm2d-paper
	@bash src/tfm2d/fidelity.sh $(TFM2D_VFB) $(BUILD)/tfm2d-paper figures "0.004 0.002 0.001" "0.005 0.01" 10 tfm2d-fidelity
	@for g in 2mm 1mm; do for f in S5 S6; do \
	  $(VFB) tfm2d-figure --out figures --name fig$$f-$$g --t0 9.6 --period 0.2 \
	    $(BUILD)/tfm2d-paper/fig$$f-schaeffer-$$g-D2 $(BUILD)/tfm2d-paper/fig$$f-srivastava-$$g-D2 \
	    $(BUILD)/tfm2d-paper/fig$$f-proposed-$$g-D2 || exit 1; done; done
	$(TFM2D_ENV) $(TFM2D_VFB) run --force models/tfm2d/mfix-authors.scene --set run.t_end=0.2 \
	  --set tfm2d.series_interval=0.001 --set output.fields=false --out $(BUILD)/tfm2d-paper/mfix-authors --quiet
	@awk '!/^#/ && NF { print $$1, $$2, $$3 }' $(BUILD)/tfm2d-paper/mfix-authors/timeseries.dat \
	  > figures/mfix-authors-dp.dat
	@echo "wrote figures/mfix-authors-dp.dat (t, plate dp [Pa], dp/W over the first cycle)"

# The 4/2/1 mm trade-off (figS5-proposed, 10 s each; about 10 min on 2 cores with build-pgo/vfb, 8.2 of them the
# 1 mm run; docs/performance.md):
# figures/tfm2d-tradeoff.{dat,gp,png}. TFM2D_TRADE_T shortens it.
TFM2D_TRADE_T ?= 10
PAPER_TARGETS += tradeoff-tfm2d
.PHONY: tradeoff-tfm2d
tradeoff-tfm2d: $(TFM2D_VFB)
	@mkdir -p figures $(BUILD)/tfm2d-tradeoff
	@for dx in 0.004 0.002 0.001; do $(TFM2D_ENV) $(TFM2D_VFB) run --force models/tfm2d/figS5-proposed.scene --set grid.dx=$$dx \
	  --set run.t_end=$(TFM2D_TRADE_T) --set output.interval=0.05 --out $(BUILD)/tfm2d-tradeoff/dx$$dx --quiet; done
	$(VFB) tfm2d-tradeoff --out figures --from $$(awk "BEGIN{print $(TFM2D_TRADE_T)/3}") --to $(TFM2D_TRADE_T) \
	  $(BUILD)/tfm2d-tradeoff/dx0.004 $(BUILD)/tfm2d-tradeoff/dx0.002 $(BUILD)/tfm2d-tradeoff/dx0.001
