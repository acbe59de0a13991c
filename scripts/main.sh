#!/usr/bin/env bash
# The main job: one CoNi-MPC HoverPoint episode on a circling target (r, v, omega) = (1, 1, 0.31),
# paper noise, printing the paper's metrics.
source "$(dirname "$0")/_venv.sh"
coni-gym eval --task hover --agent coni-mpc --target circle --r 1 --v 1 --omega 0.31 \
  --episodes 1 --seed 0 "$@"
