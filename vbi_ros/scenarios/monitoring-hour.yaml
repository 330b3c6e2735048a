# monitoring-hour: Example 3 bridge for one hour from 12:00: weekday traffic both ways, temperature, ambient excitation, a crack appearing at 12:20 and growing until 12:40
# A quick version of monitoring-day (same bridge, traffic, sensors) for tries: 1 h from 12:00.
# Where every default comes from: docs/presets.md (section monitoring presets) and docs/monitoring.md.
version: 1
name: monitoring-hour
description: "Example 3 bridge for one hour from 12:00: weekday traffic both ways, temperature, ambient excitation, a crack appearing at 12:20 and growing until 12:40"
seed: 0
bridge:
  pieces:
    # spans 35 + 50 + 35 m (as vbi_ros/physics/presets.py EX3): parabolic haunches from 2.0 m at
    # the abutments and mid-span to 4.5 m over the piers
    - {type: haunch, length: 35.0, E: 3.0e+10, rho: 2400.0, b: 7.5, h_start: 2.0, h_end: 4.5}
    - {type: haunch, length: 25.0, E: 3.0e+10, rho: 2400.0, b: 7.5, h_start: 4.5, h_end: 2.0}
    - {type: haunch, length: 25.0, E: 3.0e+10, rho: 2400.0, b: 7.5, h_start: 2.0, h_end: 4.5}
    - {type: haunch, length: 35.0, E: 3.0e+10, rho: 2400.0, b: 7.5, h_start: 4.5, h_end: 2.0}
  supports:
    - {x: 0.0, type: pinned}
    - {x: 35.0, type: pinned}
    - {x: 85.0, type: pinned}
    - {x: 120.0, type: pinned}
  damping: 0.015                 # modal damping ratio: assumption (1.5 %; docs/presets.md)
  n_modes: 9
  modal_method: exact
  fe: {elements_per_piece: 4, max_element_length: 0.5}
cracks: []
crack_variant: paper
road:
  type: rough
  class: A                       # ISO 8608 class A (very good): a maintained highway deck (assumption)
solver:
  dt: 0.001                      # 9th mode 244 rad/s: Newmark period error 0.5 %
  duration: 1h
start_hour: 12.0
traffic:
  approach_length: 30.0          # m: a car body (1.2 Hz, zeta 0.3) settles on the road before the deck
  # templates: the defaults (car: quarter car 1450 +- 300 kg at 25 +- 3 m/s; truck: the Table 3
  # 7-DOF truck scaled to 26 332 +- 4000 kg at 22 +- 2.5 m/s; docs/monitoring.md)
  lanes:
    # weekday hourly profile (shape: commuter peaks at 08:00 and 17:00, night minimum 0.4 %/h),
    # 8000 vehicles/day per direction, 12 % trucks, 1.5 s minimum headway (docs/presets.md)
    - {name: eastbound, direction: 1, lane_offset: -1.875, min_headway: 1.5,
       hourly: [67, 42, 34, 34, 50, 126, 335, 545, 586, 461, 419, 436, 461, 461, 477, 528, 612, 628, 519, 385, 293, 235, 168, 101],
       fleet: {car: 0.88, truck: 0.12}}
    - {name: westbound, direction: -1, lane_offset: 1.875, min_headway: 1.5,
       hourly: [67, 42, 34, 34, 50, 126, 335, 545, 586, 461, 419, 436, 461, 461, 477, 528, 612, 628, 519, 385, 293, 235, 168, 101],
       fleet: {car: 0.88, truck: 0.12}}
environment:
  material: concrete             # k_E = -3e-3 /K (docs/monitoring.md: an assumption within Xia et al. 2006)
  temperature: {type: daily, mean: 12.0, daily_amplitude: 5.0, daily_peak_hour: 15.0, noise_std: 1.0}
ambient:
  # band-limited white noise on 6 independent 20 m segments: about 1 mg rms at mid-span
  # between vehicles (ambient levels of road bridges: 0.1-10 mg; docs/presets.md)
  spectrum: {type: white_noise, S0: 400.0}
  spatial: independent
  n_segments: 6
damage:
  cracks:
    # mid central span: 0.2 m deep at 20 min, growing linearly to 0.8 m at 40 min
    - {x: 60.0, times: [1200.0, 2400.0], depths: [0.2, 0.8]}
  depth_step: 0.1                # m: a new damage state per 0.1 m of growth (5 % of the 2 m section)
truth_rate: 1.0
sensors:
  # SHM rates: accelerations at 100 Hz (MEMS noise 25 ug/sqrt(Hz)), strain at 100 Hz (1 ue rms)
  - {id: span1_accel, type: accelerometer, x: 17.5, rate: 100.0, noise: {density: 2.5e-4}}
  - {id: span2_accel, type: accelerometer, x: 60.0, rate: 100.0, noise: {density: 2.5e-4}}
  - {id: span3_accel, type: accelerometer, x: 102.5, rate: 100.0, noise: {density: 2.5e-4}}
  - {id: span2_strain, type: strain_gauge, x: 60.0, rate: 100.0, noise: {rms: 1.0e-6}}
  # structure temperature every 10 s (0.1 K rms, a PT100-class sensor; the slowest rate the
  # anti-alias filter allows at 1 kHz)
  - {id: span2_temp, type: temperature, x: 60.0, rate: 0.1, noise: {rms: 0.1}}
output: {epoch: 1.0, clock_rate: 10.0, marker_rate: 0.1}   # markers every 10 s (46 % of a bag's bytes at 25 Hz)
