# Validation episodes for choosing between training runs (seeds 10,000+, the training's own
# validation range; never a seed of the benchmark suite v1). Not a benchmark: a run is chosen on
# these, then scored on v1's splits.
#
#   coni-gym benchmark --agent runs/RUN/best_model.zip --suite validation --json
suite: coni-gym-validation
description: "Validation episodes (seeds 10,000+) for choosing between training runs; not a benchmark."
splits:
  hover-val:
    description: "HoverPoint, eight (r, v, omega, target) configurations of the training ranges, 2 seeds each; ideal profile, paper noise."
    episodes:
      - {task: hover, target: circle, r: 1.0, v: 1.0, omega: 0.5, sim_profile: ideal, noise: paper, seed: 10000}
      - {task: hover, target: circle, r: 1.0, v: 1.0, omega: 0.5, sim_profile: ideal, noise: paper, seed: 10001}
      - {task: hover, target: circle, r: 0.5, v: 1.0, omega: 1.5, sim_profile: ideal, noise: paper, seed: 10100}
      - {task: hover, target: circle, r: 0.5, v: 1.0, omega: 1.5, sim_profile: ideal, noise: paper, seed: 10101}
      - {task: hover, target: random, r: 2.0, v: 1.5, omega: 1.5, sim_profile: ideal, noise: paper, seed: 10200}
      - {task: hover, target: random, r: 2.0, v: 1.5, omega: 1.5, sim_profile: ideal, noise: paper, seed: 10201}
      - {task: hover, target: s-shape, r: 2.5, v: 2.0, omega: 1.0, sim_profile: ideal, noise: paper, seed: 10300}
      - {task: hover, target: s-shape, r: 2.5, v: 2.0, omega: 1.0, sim_profile: ideal, noise: paper, seed: 10301}
      - {task: hover, target: deck, r: 1.5, v: 1.0, omega: 1.0, sim_profile: ideal, noise: paper, seed: 10400}
      - {task: hover, target: deck, r: 1.5, v: 1.0, omega: 1.0, sim_profile: ideal, noise: paper, seed: 10401}
      - {task: hover, target: circle, r: 3.0, v: 0.5, omega: 0.5, sim_profile: ideal, noise: paper, seed: 10500}
      - {task: hover, target: circle, r: 3.0, v: 0.5, omega: 0.5, sim_profile: ideal, noise: paper, seed: 10501}
      - {task: hover, target: s-shape, r: 1.2, v: 1.8, omega: 0.3, sim_profile: ideal, noise: paper, seed: 10600}
      - {task: hover, target: s-shape, r: 1.2, v: 1.8, omega: 0.3, sim_profile: ideal, noise: paper, seed: 10601}
      - {task: hover, target: random, r: 2.2, v: 0.8, omega: 1.2, sim_profile: ideal, noise: paper, seed: 10700}
      - {task: hover, target: random, r: 2.2, v: 0.8, omega: 1.2, sim_profile: ideal, noise: paper, seed: 10701}
  hover-val-wide:
    # drawn as v1's hover-heldout is (scripts/make_benchmark_suite.py), from its own generator:
    # rng = numpy.random.default_rng(10900); per episode i: r = U(0, 2), v = U(0, 2),
    # omega = U(0.01, 2.01), each rounded to 0.01; target (random, s-shape, deck)[i % 3]
    description: "HoverPoint on random, s-shape and deck targets (6 each), (r, v, omega) drawn over the fixed-point ranges (r from 0, which hover-val's configurations do not reach); ideal profile, paper noise."
    episodes:
      - {task: hover, target: random, r: 1.89, v: 1.53, omega: 1.75, sim_profile: ideal, noise: paper, seed: 10900}
      - {task: hover, target: s-shape, r: 1.01, v: 1.84, omega: 0.25, sim_profile: ideal, noise: paper, seed: 10901}
      - {task: hover, target: deck, r: 1.19, v: 1.71, omega: 0.59, sim_profile: ideal, noise: paper, seed: 10902}
      - {task: hover, target: random, r: 1.98, v: 0.78, omega: 0.9, sim_profile: ideal, noise: paper, seed: 10903}
      - {task: hover, target: s-shape, r: 0.69, v: 1.73, omega: 1.92, sim_profile: ideal, noise: paper, seed: 10904}
      - {task: hover, target: deck, r: 1.54, v: 1.28, omega: 1.43, sim_profile: ideal, noise: paper, seed: 10905}
      - {task: hover, target: random, r: 1.38, v: 1.51, omega: 1.2, sim_profile: ideal, noise: paper, seed: 10906}
      - {task: hover, target: s-shape, r: 2.0, v: 1.82, omega: 0.89, sim_profile: ideal, noise: paper, seed: 10907}
      - {task: hover, target: deck, r: 1.44, v: 0.55, omega: 0.98, sim_profile: ideal, noise: paper, seed: 10908}
      - {task: hover, target: random, r: 1.81, v: 0.06, omega: 0.19, sim_profile: ideal, noise: paper, seed: 10909}
      - {task: hover, target: s-shape, r: 0.58, v: 0.73, omega: 1.92, sim_profile: ideal, noise: paper, seed: 10910}
      - {task: hover, target: deck, r: 0.47, v: 0.04, omega: 0.77, sim_profile: ideal, noise: paper, seed: 10911}
      - {task: hover, target: random, r: 0.2, v: 0.84, omega: 1.97, sim_profile: ideal, noise: paper, seed: 10912}
      - {task: hover, target: s-shape, r: 1.3, v: 0.79, omega: 1.36, sim_profile: ideal, noise: paper, seed: 10913}
      - {task: hover, target: deck, r: 1.77, v: 1.1, omega: 0.92, sim_profile: ideal, noise: paper, seed: 10914}
      - {task: hover, target: random, r: 1.05, v: 0.03, omega: 0.8, sim_profile: ideal, noise: paper, seed: 10915}
      - {task: hover, target: s-shape, r: 0.13, v: 0.67, omega: 0.72, sim_profile: ideal, noise: paper, seed: 10916}
      - {task: hover, target: deck, r: 1.63, v: 0.74, omega: 0.17, sim_profile: ideal, noise: paper, seed: 10917}
  orbit-val:
    description: "Orbit, eight (r, v, omega, target) configurations of the training ranges, 2 seeds each; ideal profile, paper noise."
    episodes:
      - {task: orbit, target: circle, r: 1.5, v: 1.0, omega: 0.5, sim_profile: ideal, noise: paper, seed: 10000}
      - {task: orbit, target: circle, r: 1.5, v: 1.0, omega: 0.5, sim_profile: ideal, noise: paper, seed: 10001}
      - {task: orbit, target: random, r: 1.5, v: 1.5, omega: 0.8, sim_profile: ideal, noise: paper, seed: 10100}
      - {task: orbit, target: random, r: 1.5, v: 1.5, omega: 0.8, sim_profile: ideal, noise: paper, seed: 10101}
      - {task: orbit, target: deck, r: 1.5, v: 1.0, omega: 0.5, sim_profile: ideal, noise: paper, seed: 10200}
      - {task: orbit, target: deck, r: 1.5, v: 1.0, omega: 0.5, sim_profile: ideal, noise: paper, seed: 10201}
      - {task: orbit, target: s-shape, r: 1.5, v: 2.0, omega: 1.0, sim_profile: ideal, noise: paper, seed: 10300}
      - {task: orbit, target: s-shape, r: 1.5, v: 2.0, omega: 1.0, sim_profile: ideal, noise: paper, seed: 10301}
      - {task: orbit, target: circle, r: 2.0, v: 0.1, omega: 1.1, sim_profile: ideal, noise: paper, seed: 10400}
      - {task: orbit, target: circle, r: 2.0, v: 0.1, omega: 1.1, sim_profile: ideal, noise: paper, seed: 10401}
      - {task: orbit, target: circle, r: 2.0, v: 1.5, omega: 0.8, sim_profile: ideal, noise: paper, seed: 10500}
      - {task: orbit, target: circle, r: 2.0, v: 1.5, omega: 0.8, sim_profile: ideal, noise: paper, seed: 10501}
      - {task: orbit, target: s-shape, r: 1.2, v: 0.8, omega: 0.9, sim_profile: ideal, noise: paper, seed: 10600}
      - {task: orbit, target: s-shape, r: 1.2, v: 0.8, omega: 0.9, sim_profile: ideal, noise: paper, seed: 10601}
      - {task: orbit, target: s-shape, r: 1.8, v: 1.2, omega: 0.6, sim_profile: ideal, noise: paper, seed: 10700}
      - {task: orbit, target: s-shape, r: 1.8, v: 1.2, omega: 0.6, sim_profile: ideal, noise: paper, seed: 10701}
  landing-val:
    description: "Landing, eight (r, v, omega, target) configurations of the training ranges, 2 seeds each; ideal profile, paper noise."
    episodes:
      - {task: landing, target: circle, r: 4.0, v: 1.0, omega: 0.31, sim_profile: ideal, noise: paper, seed: 10000}
      - {task: landing, target: circle, r: 4.0, v: 1.0, omega: 0.31, sim_profile: ideal, noise: paper, seed: 10001}
      - {task: landing, target: circle, r: 4.0, v: 1.0, omega: 0.71, sim_profile: ideal, noise: paper, seed: 10100}
      - {task: landing, target: circle, r: 4.0, v: 1.0, omega: 0.71, sim_profile: ideal, noise: paper, seed: 10101}
      - {task: landing, target: random, r: 3.5, v: 1.0, omega: 1.0, sim_profile: ideal, noise: paper, seed: 10200}
      - {task: landing, target: random, r: 3.5, v: 1.0, omega: 1.0, sim_profile: ideal, noise: paper, seed: 10201}
      - {task: landing, target: s-shape, r: 4.5, v: 1.5, omega: 0.8, sim_profile: ideal, noise: paper, seed: 10300}
      - {task: landing, target: s-shape, r: 4.5, v: 1.5, omega: 0.8, sim_profile: ideal, noise: paper, seed: 10301}
      - {task: landing, target: deck, r: 4.0, v: 1.0, omega: 0.8, sim_profile: ideal, noise: paper, seed: 10400}
      - {task: landing, target: deck, r: 4.0, v: 1.0, omega: 0.8, sim_profile: ideal, noise: paper, seed: 10401}
      - {task: landing, target: circle, r: 3.0, v: 0.5, omega: 1.5, sim_profile: ideal, noise: paper, seed: 10500}
      - {task: landing, target: circle, r: 3.0, v: 0.5, omega: 1.5, sim_profile: ideal, noise: paper, seed: 10501}
      - {task: landing, target: s-shape, r: 5.0, v: 2.0, omega: 0.5, sim_profile: ideal, noise: paper, seed: 10600}
      - {task: landing, target: s-shape, r: 5.0, v: 2.0, omega: 0.5, sim_profile: ideal, noise: paper, seed: 10601}
      - {task: landing, target: circle, r: 3.7, v: 0.3, omega: 1.0, sim_profile: ideal, noise: paper, seed: 10700}
      - {task: landing, target: circle, r: 3.7, v: 0.3, omega: 1.0, sim_profile: ideal, noise: paper, seed: 10701}
  landing-val-wide:
    # drawn as v1's landing-heldout is (scripts/make_benchmark_suite.py), from its own generator:
    # rng = numpy.random.default_rng(10800); per episode i: r = U(3, 5), v = U(0, 2),
    # omega = U(0.01, 2.01), each rounded to 0.01; target (random, s-shape, deck)[i % 3]
    description: "Landing on random, s-shape and deck targets (6 each), (r, v, omega) drawn over the training ranges (omega up to 2 rad/s, which landing-val's configurations do not reach); ideal profile, paper noise."
    episodes:
      - {task: landing, target: random, r: 4.57, v: 0.08, omega: 0.45, sim_profile: ideal, noise: paper, seed: 10800}
      - {task: landing, target: s-shape, r: 3.63, v: 1.63, omega: 0.25, sim_profile: ideal, noise: paper, seed: 10801}
      - {task: landing, target: deck, r: 3.91, v: 0.08, omega: 1.43, sim_profile: ideal, noise: paper, seed: 10802}
      - {task: landing, target: random, r: 4.74, v: 1.07, omega: 0.37, sim_profile: ideal, noise: paper, seed: 10803}
      - {task: landing, target: s-shape, r: 3.66, v: 1.51, omega: 1.32, sim_profile: ideal, noise: paper, seed: 10804}
      - {task: landing, target: deck, r: 3.84, v: 0.78, omega: 1.83, sim_profile: ideal, noise: paper, seed: 10805}
      - {task: landing, target: random, r: 4.65, v: 1.63, omega: 0.99, sim_profile: ideal, noise: paper, seed: 10806}
      - {task: landing, target: s-shape, r: 3.74, v: 1.32, omega: 1.28, sim_profile: ideal, noise: paper, seed: 10807}
      - {task: landing, target: deck, r: 4.01, v: 1.5, omega: 1.02, sim_profile: ideal, noise: paper, seed: 10808}
      - {task: landing, target: random, r: 3.62, v: 1.52, omega: 2.0, sim_profile: ideal, noise: paper, seed: 10809}
      - {task: landing, target: s-shape, r: 3.84, v: 0.46, omega: 0.73, sim_profile: ideal, noise: paper, seed: 10810}
      - {task: landing, target: deck, r: 3.38, v: 1.96, omega: 1.12, sim_profile: ideal, noise: paper, seed: 10811}
      - {task: landing, target: random, r: 3.52, v: 1.48, omega: 1.24, sim_profile: ideal, noise: paper, seed: 10812}
      - {task: landing, target: s-shape, r: 3.86, v: 0.29, omega: 0.18, sim_profile: ideal, noise: paper, seed: 10813}
      - {task: landing, target: deck, r: 4.88, v: 0.3, omega: 0.46, sim_profile: ideal, noise: paper, seed: 10814}
      - {task: landing, target: random, r: 4.75, v: 1.01, omega: 1.15, sim_profile: ideal, noise: paper, seed: 10815}
      - {task: landing, target: s-shape, r: 4.24, v: 1.61, omega: 1.96, sim_profile: ideal, noise: paper, seed: 10816}
      - {task: landing, target: deck, r: 3.18, v: 0.94, omega: 1.03, sim_profile: ideal, noise: paper, seed: 10817}
  rings-val:
    description: "RingCrossing on slow circle and s-shape targets, eight (v, omega) configurations of the rings split's ranges (v in [0, 0.4], omega in [0.01, 0.51]), 2 seeds each; ideal profile, paper noise."
    episodes:
      - {task: rings, target: circle, r: null, v: 0.05, omega: 0.25, sim_profile: ideal, noise: paper, seed: 10000}
      - {task: rings, target: circle, r: null, v: 0.05, omega: 0.25, sim_profile: ideal, noise: paper, seed: 10001}
      - {task: rings, target: s-shape, r: null, v: 0.1, omega: 0.45, sim_profile: ideal, noise: paper, seed: 10100}
      - {task: rings, target: s-shape, r: null, v: 0.1, omega: 0.45, sim_profile: ideal, noise: paper, seed: 10101}
      - {task: rings, target: circle, r: null, v: 0.35, omega: 0.1, sim_profile: ideal, noise: paper, seed: 10200}
      - {task: rings, target: circle, r: null, v: 0.35, omega: 0.1, sim_profile: ideal, noise: paper, seed: 10201}
      - {task: rings, target: s-shape, r: null, v: 0.3, omega: 0.05, sim_profile: ideal, noise: paper, seed: 10300}
      - {task: rings, target: s-shape, r: null, v: 0.3, omega: 0.05, sim_profile: ideal, noise: paper, seed: 10301}
      - {task: rings, target: circle, r: null, v: 0.2, omega: 0.4, sim_profile: ideal, noise: paper, seed: 10400}
      - {task: rings, target: circle, r: null, v: 0.2, omega: 0.4, sim_profile: ideal, noise: paper, seed: 10401}
      - {task: rings, target: s-shape, r: null, v: 0.15, omega: 0.2, sim_profile: ideal, noise: paper, seed: 10500}
      - {task: rings, target: s-shape, r: null, v: 0.15, omega: 0.2, sim_profile: ideal, noise: paper, seed: 10501}
      - {task: rings, target: circle, r: null, v: 0.4, omega: 0.3, sim_profile: ideal, noise: paper, seed: 10600}
      - {task: rings, target: circle, r: null, v: 0.4, omega: 0.3, sim_profile: ideal, noise: paper, seed: 10601}
      - {task: rings, target: s-shape, r: null, v: 0.02, omega: 0.5, sim_profile: ideal, noise: paper, seed: 10700}
      - {task: rings, target: s-shape, r: null, v: 0.02, omega: 0.5, sim_profile: ideal, noise: paper, seed: 10701}
