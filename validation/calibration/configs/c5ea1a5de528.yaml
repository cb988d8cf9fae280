calibrate:
  cohesion_tolerance: 0.05
  confirm_candidates: 2
  confirm_fidelity: null
  confirm_trials: 16
  explore_fidelity: draft
  explore_trials: 12
  finite_difference_step: 0.1
  friction_angle_tolerance_deg: 0.5
  normal_stresses_kpa:
  - null
  - 25
  - 50
  - 75
  - 100
  packing_seeds: null
  parallel_runs: 2
  parameters:
    bond_strength_kpa:
    - 10.0
    - 35.0
    contact_friction:
    - 0.0
    - 0.05
  resolve_runs: 500
  search: gaussian_process
  use_calibrated: true
calibration:
  cohesion_tolerance: 0.15
  friction_angle_tolerance_deg: 1.0
  peak_window_mm: 0.6
convergence:
  base_preset: draft
  damping_ladder:
  - 0.2
  - 0.1
  - 0.05
  - 0.02
  - 0.0
  damping_ladder_speed_m_s: 0.05
  direct_shear_normal_stresses_kpa:
  - null
  - 25
  - 100
  direct_shear_record_interval_mm: null
  extra_packing_seeds:
  - 4
  - 5
  - 6
  - 7
  - 8
  extra_seeds_from_speed_m_s: 0.0125
  grouser_lambdas:
  - 0.4
  - 0.62
  - 1.4
  grouser_record_interval_mm: 0.01
  packing_seeds:
  - 1
  - 2
  - 3
  past_target_direct_shear_normal_stresses_kpa: []
  past_target_grouser_lambdas:
  - 0.62
  shear_local_damping: 0.0
  shear_ramp_mm: 0.5
  shear_speeds_m_s:
  - 0.1
  - 0.05
  - 0.025
  - 0.0125
  - 0.00625
  - 0.003125
  target_direct_shear_normal_stresses_kpa:
  - null
  target_grouser_lambdas:
  - 0.62
  - 0.4
  target_inertial_number: 0.001
dem_run:
  normal_stress_tolerance: 0.05
  threads: 1
  timeout_min: 240
dem_soil:
  bond_strength_kpa: 20.0
  consolidation_contact_friction: null
  contact_friction: 0.01
  local_damping: 0.2
  monitor_interval_steps: 1
  residual_shear_from_mm: null
  residual_shear_speed_m_s: null
  rolling_friction: 0.0
  rolling_stiffness: 0.0
  servo_stiffness_interval_steps: null
  shear_local_damping: 0.2
  shear_ramp_mm: 0.0
  stiffness_ratio: 1.0
  timestep_safety: 0.5
  young_modulus_mpa: 5.0
direct_shear:
  box_height_mm: 20.0
  box_length_mm: 61.8
  normal_stresses_kpa:
  - 25
  - 50
  - 75
  - 100
  packing_seeds:
  - 1
  - 2
  particle_density_kg_m3: 2650
  radius_max_mm: 0.4
  radius_min_mm: 0.1
fidelity: quasi_static
fidelity_presets:
  draft:
    radius_scale: 2.0
    record_interval_mm: 0.05
    shear_distance_mm: 5.0
    shear_speed_m_s: 0.2
  paper:
    radius_scale: 1.0
    record_interval_mm: 0.05
    shear_distance_mm: 15.0
    shear_speed_m_s: 0.05
  quasi_static:
    off_track_drag_time_ms: 1.0
    radius_scale: 2.0
    record_interval_mm: 0.01
    shear_distance_mm: 5.0
    shear_local_damping: 0.0
    shear_ramp_mm: 0.5
    shear_speed_m_s: 0.0125
  slow_draft:
    radius_scale: 2.0
    record_interval_mm: 0.05
    shear_distance_mm: 10.0
    shear_speed_m_s: 0.05
  standard:
    radius_scale: 1.5
    record_interval_mm: 0.05
    shear_distance_mm: 10.0
    shear_speed_m_s: 0.1
fidelity_study:
  base_preset: draft
  direct_shear_normal_stress_kpa: 50
  error_budget_relative: 0.1
  grouser_lambda: 0.6
  ladders:
    local_damping:
    - 0.4
    - 0.2
    - 0.1
    precision:
    - double
    - longdouble
    radius_scale:
    - 2.5
    - 2.0
    - 1.5
    - 1.0
    shear_speed_m_s:
    - 0.4
    - 0.2
    - 0.1
    - 0.05
    timestep_safety:
    - 0.8
    - 0.5
    - 0.25
  packing_seeds:
  - 1
  - 2
  - 3
  presets:
  - draft
  - slow_draft
  - standard
  - paper
grouser:
  bed_depth_mm: 20.0
  bed_length_mm: 80.0
  grouser_thickness_mm: 1.0
  lambdas:
  - 0.4
  - 0.5
  - 0.6
  - 0.62
  - 0.7
  - 0.8
  - 0.9
  - 1.0
  - 1.1
  - 1.2
  - 1.3
  - 1.4
  model_height_mm: 8.0
  normal_stress_kpa: null
  packing_seeds:
  - 1
  - 2
  - 3
influence_range:
  bin_width_mm: 4.0
  box_height_mm: 40.0
  box_length_mm: 160.0
  normal_stress_kpa: null
  snapshot_displacements_mm:
  - 1
  - 5
  - 10
  - 15
  threshold: 0.5
operating_strength:
  fidelity: draft
  normal_stresses_kpa:
  - null
  - 5
  - 10
  packing_seeds:
  - 1
  - 2
  - 3
  - 4
  - 5
  shear_local_damping: 0.0
  shear_ramp_mm: 0.5
  shear_speed_m_s: 0.025
scale_transfer:
  deep_bed_factor: 2.0
  fidelity: quasi_static
  grouser_lambda: 0.62
  grouser_scales:
  - 1
  - 2
  - 3
  packing_seeds:
  - 1
  - 2
  - 3
  record_interval_mm: null
  shear_local_damping: null
  shear_ramp_mm: null
  shear_speed_m_s: 0.025
soil:
  cohesion_kpa: 4.32
  friction_angle_deg: 3.76
  name: bentonite simulant, 120 % water content
track_check:
  contact_length_mm: 60.0
  lambdas:
  - 0.4
  - 0.62
  - 1.4
  margin_pitches: 1
  off_track_drag_time_ms: null
  periods_per_job: 6
  records_per_period: 32
  slips:
  - 0.1
  - 0.3
  steady_periods: 8
traction:
  displacement_scale_exponent: 1.0
  fluctuation_limit: 0.1
  law: magic_formula
  phases_per_period: 256
  slips:
  - 0.02
  - 0.05
  - 0.1
  - 0.2
  - 0.3
  - 0.5
  - 0.8
vehicle:
  displaced_mass_t: 8.0
  grouser_height_m: 0.13
  grouser_spacing_m: 0.21
  mass_t: 9.5
  name: Kunlong 500
  track_count: 2
  track_length_m: 2.75
  track_width_m: 0.75
