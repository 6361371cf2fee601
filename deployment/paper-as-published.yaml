# The paper's section 5 scenario with the controller exactly as published:
# 4-state fuzzy observer (eq. 20) and 4-step backstepping (eq. 33-59) with
# the published gains, typos corrected as listed in docs/deviations.md.
# Measured: it diverges within the first steps (u_m(0) is about -5.4e5 N m);
# the run stops cleanly and reports it (exit code 3).
name: paper-as-published
description: Section 5 scenario, published 4-state design and gains (diverges)
seed: 1
period: 0.001
duration: 30.0
mode: lockstep
transport: local

components:
  # First, so that its chi_1 column comes first in the recording (the order of
  # execution follows the wiring, not this list).
  metrics:
    type: run_metrics     # chi_1 = y - y_d against the funnel; summary figures and verdict
  reference:
    type: reference
    params: {shape: sine, amplitude: 0.4, frequency: 0.4, mu_0: 0.3, mu_inf: 0.01, mu_rate: 0.5}

  plant:
    type: plant
    params:
      initial_state: [0.1, 0.0, 0.0, 0.0]
      substeps: 10
      disturbance_amplitude: 5.0
      disturbance_frequency: 0.5

  sensor:
    type: sensor

  observer:
    type: fuzzy_observer
    params:
      states: 4
      gains: [10.0, 160.0, 160.0, 500.0]       # K of section 5

  controller:
    type: ppc_controller
    params:
      design: published
      fault_compensation: true
      observer_gains: [10.0, 160.0, 160.0, 500.0]
      c: [100.0, 50.0, 60.0, 70.0]             # c_1..c_4
      kappa: [0.1, 0.1, 0.1]                   # kappa_i = 0.1
      p: 0.95
      tau: 1.0
      k_psi: 2.5                               # (4 + tau)/2 as printed in (33)
      gamma: [1.0, 1.0, 1.0, 1.0]              # gamma_i = 1
      sigma: [1.0, 1.0, 1.0, 1.0]              # sigma_i = 1
      gamma_varpi: 1.0                         # not given in the paper: chosen
      sigma_varpi: 1.0
      gamma_r: 1.0
      sigma_r: 1.0
      varpi_hat_0: 1.0
      r_hat_0: 0.0

  fault_injector:
    type: fault_injector  # applies the actuator faults below

  recorder:
    type: recorder

# The paper's intermittent actuator fault (section 5, eq. 6-7): u = eta u_m + u_k
# with eta = 0.8, u_k = 5 N m on [5, 10), [15, 20), [25, 30) s.
faults:
  paper:
    kind: actuator.effectiveness
    target: actuation
    schedule: {periodic: {period: 10.0, duty: 0.5, phase: 5.0}}
    params: {eta: 0.8, u_k: 5.0}
