#!/usr/bin/env bash
# The main job: one CoNi-MPC HoverPoint episode on a circling target (r, v, omega) = (1, 1, 0.31),
# paper noise: prints the paper's metrics, writes a rerun recording and a plot under out/.
source "$(dirname "$0")/_venv.sh"
mkdir -p out
coni-gym eval --task hover --agent coni-mpc --target circle --r 1 --v 1 --omega 0.31 \
  --episodes 1 --seed 0 --record out/coni_mpc_hover.rrd --plot out/coni_mpc_hover.png "$@"
