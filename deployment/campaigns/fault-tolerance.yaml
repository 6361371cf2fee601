# The default campaign (docs/campaigns.md, docs/campaigns/fault-tolerance.md):
# how the section 5 closed loop tolerates the intermittent actuator fault of
# eq. 6-7 over its severity - effectiveness eta, bias u_k and how often it
# comes back - for the paper's controller with and without fault compensation,
# with the observer fed the applied or the commanded torque, and for the PID
# and ADRC baselines, and for the paper's controller against a motor that
# saturates at 300 N m (about 3x the fault-free peak torque).
# 7 variants x 180 points + 7 golden runs = 1267 runs.
name: fault-tolerance
description: Intermittent actuator fault severity (eta, u_k, period) x controller variants, section 5 scenario
base: ../paper.yaml
set:
  # RK4 at 5 kHz instead of 10: max |delta_f - reference| 2.6e-6 rad over the
  # 30 s (test PaperScenario.FiveSubstepsStayWithinMicroradiansOfTheReference).
  components.plant.params.substeps: 5
variants:
  ftc: {}                                   # the working variant, observer fed the applied torque (paper.yaml)
  ftc_commanded:                            # ... fed the commanded torque: what a real observer sees
    components.observer.params.torque_input: commanded
  ftc_torque_limit:                         # a motor that saturates: |u| <= 300 N m
    components.plant.params.torque_limit: 300.0
  no_ftc:
    components.controller.params.fault_compensation: false
  no_ftc_commanded:
    components.controller.params.fault_compensation: false
    components.observer.params.torque_input: commanded
  pid:
    components.controller: {type: pid_controller, params: {kp: 940.0, ki: 4000.0, kd: 30.0, derivative_filter: 0.002, tracking_time: 0.05}}
  adrc:
    components.controller: {type: adrc_controller, params: {controller_bandwidth: 40.0, observer_bandwidth: 160.0, eso_substeps: 10}}
axes:
  eta: {path: faults.paper.params.eta, linear: {from: 0.1, to: 1.0, count: 10}}
  u_k: {path: faults.paper.params.u_k, values: [0, 5, 10, 20, 35, 50]}
  period: {path: faults.paper.schedule.periodic.period, values: [2.0, 5.0, 10.0]}
sampling: grid
repeat: 1
golden: true
keep: metrics                             # failures: 22 MB of CSV per failing run
run_time_limit: 120
report: {x: eta, y: u_k}
