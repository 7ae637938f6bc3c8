# Parameters of the sun_sensor_sim node (simulated raw telemetry + truth).
# Keyed /**/sun_sensor_sim so it loads in any namespace.
/**/sun_sensor_sim:
  ros__parameters:
    # sensors: [quadrant, psd]   # which kinds to simulate (default: every registered kind)
    rate_hz: 50.0                # telemetry rate per sensor (Hz)
    seed: 0                      # noise generator seed (runs are reproducible)
    duration_s: 0.0              # 0: run until SIGINT
    publish_clock: false         # true: publish /clock and stamp with simulation time
    start_time_s: 1000.0         # simulation time of the first step (with publish_clock)
    wait_for_subscribers: false  # true: start when every raw and truth topic has a subscriber
    wait_timeout_s: 30.0
    reliable: true               # raw and truth publishers reliable (else best effort)
    quadrant:
      params_file: ''            # quadrant node YAML to build the simulator from ('' nominal)
      noise_sigma_v: 0.0066      # 0.2 % of the 3.3 V full scale; < 0: the YAML value
      adc_bits: 12               # < 0: the YAML value
      source_diameter_deg: 0.53  # the sun's disc
      albedo_v: 0.0
    array:
      params_file: ''            # array node YAML to build the simulator from ('' nominal)
      noise_sigma: 0.01          # 1 % of full scale
      readout_bits: -1           # < 0: the YAML value
      n_reads: 1
      readout_error_rate: 0.0
      stray_light: 0.0
    motion:
      kind: cone                 # cone (keyframed spin) | spin | tumble | fixed
      spin_rate_deg_s: 36.0      # spin about the boresight
      # [t, off-boresight deg] keyframes: near boresight, out of the quadrant's +-5 deg and
      # the array's +-51.5 deg fields of view, back, (eclipse), tumble behind, back.
      cone_keyframes: [0.0, 2.0, 6.0, 3.5, 11.0, 70.0, 13.0, 2.5, 16.0, 2.5, 18.0, 180.0,
                       20.0, 2.0]
      cone_deg: 3.0
      tumble_rate_deg_s: 12.0
      tumble_axis: [1.0, 0.4, 0.0]
      fixed_angles_deg: [1.0, -2.0]
      eclipse_windows_s: [13.0, 15.0]
      period_s: 20.0
      loop: true
