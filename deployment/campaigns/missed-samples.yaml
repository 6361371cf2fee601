# Missed samples (docs/faults.md, "Missed samples"): how long the section 5 loop
# survives bursts of samples that never arrive - the network lost them, or in
# real time they came after the consumer's deadline - when the observer and
# the controller reuse the last sample they got as if it were current, against
# predicting it (`missed_inputs: predict`, the default). Bursts are Poisson
# onsets, 10 per second from t = 1 s, of exponential length with the given
# mean, on the measurement (the sensor's y, to the observer and the
# controller) or on the reference (to the controller); 10 seeds each.
# The ADRC baseline the same way (its extended state observer predicts).
# 8 variants (2 controllers x 2 topics x reuse / predict) x 5 burst lengths x
# 10 repeats + 8 golden runs = 408 runs.
name: missed-samples
description: Bursts of lost measurement / reference samples, held by the consumers, reused or predicted
base: ../paper.yaml
set:
  components.plant.params.substeps: 5       # as in fault-tolerance.yaml
  faults.lost:
    kind: communication.drop
    target: measurement
    consumers: [observer, controller]
    schedule: {random: {rate: 10.0, mean_duration: 0.004, start: 1.0}}
variants:
  measurement_predict: {}                   # the default (paper.yaml)
  measurement_reuse:
    components.observer.params.missed_inputs: reuse
    components.controller.params.missed_inputs: reuse
  reference_predict:
    faults.lost.target: reference
    faults.lost.consumers: [controller]
  reference_reuse:
    faults.lost.target: reference
    faults.lost.consumers: [controller]
    components.controller.params.missed_inputs: reuse
  adrc_measurement_predict:
    components.controller: {type: adrc_controller, params: {controller_bandwidth: 40.0, observer_bandwidth: 160.0, eso_substeps: 10}}
    faults.lost.consumers: [controller]
  adrc_measurement_reuse:
    components.controller: {type: adrc_controller, params: {controller_bandwidth: 40.0, observer_bandwidth: 160.0, eso_substeps: 10, missed_inputs: reuse}}
    faults.lost.consumers: [controller]
  adrc_reference_predict:
    components.controller: {type: adrc_controller, params: {controller_bandwidth: 40.0, observer_bandwidth: 160.0, eso_substeps: 10}}
    faults.lost.target: reference
    faults.lost.consumers: [controller]
  adrc_reference_reuse:
    components.controller: {type: adrc_controller, params: {controller_bandwidth: 40.0, observer_bandwidth: 160.0, eso_substeps: 10, missed_inputs: reuse}}
    faults.lost.target: reference
    faults.lost.consumers: [controller]
axes:
  burst: {path: faults.lost.schedule.random.mean_duration, values: [0.002, 0.004, 0.008, 0.016, 0.032]}
sampling: grid
repeat: 10
golden: true
keep: metrics
report: {x: burst}
