# Coarse sun sensor (CSS): one cosine-law photodiode on each face of the
# spacecraft, +X, -X, +Y, -Y, +Z, -Z, in the body axes (mounting.rpy_deg
# zero). Parameters of the css_sun_sensor node, keyed /**/ so it loads in any
# namespace. Telemetry: a 1 x 6 image, column k diode k (32FC1 volts or
# 16UC1 counts).
#
# Nominal values: 12-bit ADC over 3.3 V, full sun 2.0 V at normal incidence,
# 1 % noise; the albedo correction of a 500 km orbit (Earth 136 deg wide,
# albedo 0.3) when an Earth direction is given. Made with:
#   sun_sensor_calibrate nominal --sensor css --out <this file>
# For a real assembly fit normals, gains and dark levels from measurements
# with sun_sensor_calibrate fit --sensor css.
/**/css_sun_sensor:
  ros__parameters:
    frame_id: css
    geometry:
      normals: [1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0,
        -1.0]
    signal:
      unit: V
      full_scale_v: 3.3
      adc_bits: 12
      counts_to_v: 0.0008058608058608059
      polarity: [1, 1, 1, 1, 1, 1]
      channel_map: [0, 1, 2, 3, 4, 5]
      channel_gain: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
      dark_offset_v: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
      noise_sigma_v: 0.02
      full_sun_v: 2.0
    albedo:
      earth_albedo: 0.3
      earth_diameter_deg: 136.0
      model_error: 0.1
      unmodelled_sigma: 0.05
      earth_max_age_s: 0.2
    calibration:
      status: nominal-model
    decoder:
      method: wls
      iterations: 8
    thresholds:
      lit_sigma: 3.0
      sun_presence: 0.2
      max_sigma_deg: 20.0
      chi2_probability: 1.0e-06
    mounting:
      rpy_deg: [0.0, 0.0, 0.0]
