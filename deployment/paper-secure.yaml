# deployment/paper-distributed.yaml secured with DDS Security (docs/security.md):
# every participant authenticates with a certificate of the deployment's CA,
# may publish only its components' outputs and subscribe only to their inputs
# (run control included), and data and discovery are encrypted (AES-GCM).
# Only `dds.security` and the domain differ (kappa = 0.1 as there); the
# recording is byte-identical to the one-process run (tests/security_test.cc).
#   sbw security init deployment/paper-secure.yaml     # CA, identities, signed documents
#   sbw launch deployment/paper-secure.yaml --out runs/paper-secure
name: paper-secure
description: Section 5 scenario, working variant, one process per component over DDS Security
seed: 1
period: 0.001        # base period [s]: controller and observer at 1 kHz
duration: 30.0       # simulated time [s]
mode: lockstep
transport: dds
dds:
  domain_id: 43
  shared_memory: true
  match_timeout: 15.0
  input_timeout: 5.0
  lease_duration: 0     # 0: the input timeout (a stall shorter than it completes)
  lookahead: 16
  security:
    enabled: true
    directory: ../runs/security/paper-secure   # relative to this file; made by `sbw security init`
    protection: encrypt                        # or sign (authenticated, readable), none (access control only)
hosts:
  localhost: {address: 127.0.0.1}

components:
  # First, so that its chi_1 column comes first in the recording (the order of
  # execution follows the wiring, not this list).
  metrics:
    type: run_metrics     # chi_1 = y - y_d against the funnel; summary figures and verdict
    process: recorder
  reference:
    type: reference
    params:
      shape: sine
      amplitude: 0.4       # y_d = 0.4 sin(0.4 t)
      frequency: 0.4
      mu_0: 0.3            # mu(t) = (0.3 - 0.01) e^{-0.5 t} + 0.01
      mu_inf: 0.01
      mu_rate: 0.5

  plant:
    type: plant
    params:
      initial_state: [0.1, 0.0, 0.0, 0.0]   # x_1(0) = 0.1, x_i(0) = 0
      substeps: 10                          # RK4 at 10 kHz
      disturbance_amplitude: 5.0            # d(t) = 5 sin(0.5 t)
      disturbance_frequency: 0.5

  sensor:
    type: sensor

  observer:
    type: fuzzy_observer
    params:
      states: 2
      gains: [120.0, 3600.0]

  controller:
    type: ppc_controller
    params:
      design: relative_degree_2
      fault_compensation: true
      observer_gains: [120.0, 3600.0]
      c: [10.0, 20.0]
      kappa: [0.1]          # the paper's own; 0.02 (paper.yaml) diverges on one period of late torques
      k_psi: 0.05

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
