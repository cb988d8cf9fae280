# The study: Song et al. 2023, "Dynamic Traction of Deep-Sea Polymetallic Nodule Collector".
# Every key is documented (meaning, unit, range) in workflow/schemas/config.schema.yaml.
# How to run it (cores, cluster) lives in profiles, not here.

# Fidelity preset used for every DEM scene: one of the names under fidelity_presets.
# Override on the command line: snakemake -j2 all --config fidelity=draft
fidelity: quasi_static

# Each preset is on the front that the fidelity study measured (README, "The fidelity study"):
# none is both costlier and further from the paper preset on every figure than another.
fidelity_presets:
  draft:
    radius_scale: 2.0          # particle radii x this (fewer, larger discs)
    shear_speed_m_s: 0.2
    shear_distance_mm: 5.0
    record_interval_mm: 0.05
  slow_draft:                  # draft's discs at the paper's shear speed: tau_max within 5 % of
    radius_scale: 2.0          # the paper preset at 1/25 of its CPU time (README)
    shear_speed_m_s: 0.05
    shear_distance_mm: 10.0
    record_interval_mm: 0.05
  standard:
    radius_scale: 1.5
    shear_speed_m_s: 0.1
    shear_distance_mm: 10.0
    record_interval_mm: 0.05
  paper:
    radius_scale: 1.0
    shear_speed_m_s: 0.05
    shear_distance_mm: 15.0
    record_interval_mm: 0.05
  quasi_static:                # the default: on the convergence study's converged side (every
    radius_scale: 2.0          # scene's tau_max, tau_res and K_omega within the seed scatter of
    shear_speed_m_s: 0.0125    # its slowest run: docs/convergence.md); draft's discs sheared
    shear_distance_mm: 5.0     # undamped from a ramped start, records fine enough for the grouser
    record_interval_mm: 0.01   # curve's early peak; not in the fidelity study
    shear_local_damping: 0.0   # a preset's own (absent: dem_soil's)
    shear_ramp_mm: 0.5
    off_track_drag_time_ms: 1.0  # the track check's own (absent: track_check's): undamped, its free
                                 # surface needs it (docs/track-check.md, "A drag off the track")

soil:
  name: bentonite simulant, 120 % water content
  cohesion_kpa: 4.32
  friction_angle_deg: 3.76

direct_shear:
  normal_stresses_kpa: [25, 50, 75, 100]
  box_length_mm: 61.8
  box_height_mm: 20.0
  radius_min_mm: 0.1
  radius_max_mm: 0.4
  particle_density_kg_m3: 2650
  packing_seeds: [1, 2]       # replicate packings: every normal stress runs once per seed and the
                              # calibration check fits all the peaks; other scenes use the first

# The calibration check: peak = maximum of a moving average of the curve over peak_window_mm;
# a Mohr-Coulomb line through the peaks must meet the soil target within the tolerances.
calibration:
  peak_window_mm: 0.6
  cohesion_tolerance: 0.15
  friction_angle_tolerance_deg: 1.0

# DEM micro-parameters of the bonded soil (YADE CohFrictMat); see docs/calibration.md.
dem_soil:
  young_modulus_mpa: 5.0
  stiffness_ratio: 1.0
  contact_friction: 0.01
  consolidation_contact_friction: null  # while packings consolidate (null: contact_friction)
  bond_strength_kpa: 20.0
  rolling_stiffness: 0.0
  rolling_friction: 0.0
  local_damping: 0.2            # while consolidating
  shear_local_damping: 0.2      # while shearing (0: no drag on the discs a moving boundary carries)
  shear_ramp_mm: 0.0            # the moving boundary reaches the shear speed over this much shear
                                # (0: at once)
  residual_shear_speed_m_s: null  # a cost lever (docs/convergence.md): the boundary speeds up to
  residual_shear_from_mm: null    # this from this much shear on, over shear_ramp_mm, so that the
                                  # curve's tail is sheared faster than its peak (null: one speed)
  timestep_safety: 0.5
  monitor_interval_steps: 1     # servo, ramp and recorder every this many steps
  servo_stiffness_interval_steps: null  # the servo re-reads its plate's contact stiffness every
                                      # this many steps (null: at every call); a cost lever

vehicle:
  name: Kunlong 500
  mass_t: 9.50
  displaced_mass_t: 8.00
  track_length_m: 2.75
  track_width_m: 0.75
  track_count: 2
  grouser_height_m: 0.13
  grouser_spacing_m: 0.21

# The grouser track-shear scene (model scale; see docs/scenes.md, "Grouser track shear").
grouser:
  lambdas: [0.4, 0.5, 0.6, 0.62, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4]   # 0.62: Kunlong 500
  packing_seeds: [1, 2, 3]     # one bed per seed, every lambda on each: the per-lambda scatter
                               # and the intervals of the traction and the recommendation
  model_height_mm: 8.0         # target grouser height in the DEM; each lambda's h is adjusted so
                               # that whole pitches b = h / lambda fill the periodic bed
  bed_length_mm: 80.0          # period of the bed along the shear direction
  bed_depth_mm: 20.0
  grouser_thickness_mm: 1.0
  normal_stress_kpa: null      # null: the vehicle's mean ground pressure

# The scale transfer (snakemake -j2 scale_transfer, issue 28 point 4; docs/scale_transfer.md):
# the grouser scene at one lambda with grouser heights scaled at the same discs (the bed, the
# grouser thickness, the shear distance and the ramp in proportion), and the first height on a
# deeper bed; does K_omega scale with h and tau_res stay, as the full-scale transfer assumes?
scale_transfer:
  grouser_lambda: 0.62             # Kunlong 500's
  grouser_scales: [1, 2, 3]        # grouser heights over grouser.model_height_mm: 8, 16, 24 mm
  deep_bed_factor: 2.0             # the first height again on a bed this many times deeper
  fidelity: quasi_static           # the discs, shear distance, record interval, speed, damping and
                                   # ramp: a key of fidelity_presets (null: the study's fidelity);
                                   # the convergence study's candidate, so the 8 mm scene is its record
  record_interval_mm: null         # null: the fidelity's (each of these four)
  shear_speed_m_s: 0.025           # quasi_static's 0.0125 would take the 24 mm scene about 301 min,
                                   # beyond dem_run.timeout_min
  shear_local_damping: null        # null: the fidelity's, else dem_soil's
  shear_ramp_mm: null
  packing_seeds: [1, 2, 3]         # at 0.025 m/s a run at 16 mm costs about 2,800 CPU-s, at
                                   # 24 mm about 9,500 (27 times one at 8 mm)

# The strength where the vehicle works (snakemake -j2 operating_strength, issue 28 point 3;
# docs/operating_strength.md): direct shear at the grouser scenes' normal stress and a little
# above, on five seeds, beside the target's Mohr-Coulomb strength there.
operating_strength:
  normal_stresses_kpa: [null, 5, 10]   # null: the grouser scenes' normal stress
  packing_seeds: [1, 2, 3, 4, 5]
  fidelity: draft                  # quasi_static's knobs at the direct shears' 0.05 mm records
  shear_speed_m_s: 0.025           # (converged there), as the convergence study runs them: the
  shear_local_damping: 0.0         # grouser stress's first three seeds are its records; about
  shear_ramp_mm: 0.5               # 150 CPU-s a run

# The shear influence range (paper section 4.3, Fig. 14-16; docs/model.md section 5.3): the
# direct-shear scene in a long box, displacement fields at the snapshot displacements, the
# influence length l(j) and its effect on the dynamic traction.
influence_range:
  box_length_mm: 160.0
  box_height_mm: 40.0
  normal_stress_kpa: null      # null: the grouser scenes' normal stress (the vehicle's mean
                               # ground pressure unless grouser.normal_stress_kpa is set)
  snapshot_displacements_mm: [1, 5, 10, 15]   # those beyond the fidelity's shear_distance_mm
                                              # are dropped (draft: 1 and 5 mm)
  threshold: 0.5               # a disc moves with the wall if |displacement| >= threshold x j;
                               # below ~0.3 the zone takes in the far soil, which drifts as a
                               # block at ~0.2 j, and l measures the box (docs/scenes.md)
  bin_width_mm: 4.0            # width of the strips along x in which l(j) is measured

traction:
  slips: [0.02, 0.05, 0.1, 0.2, 0.3, 0.5, 0.8]
  phases_per_period: 256
  fluctuation_limit: 0.10
  law: magic_formula           # the fitted law the traction uses (one of dpnc.laws.LAWS)
  displacement_scale_exponent: 1.0   # the laws carried to the vehicle's grouser with
                               # j (h_model / h_vehicle)^a: 1 is geometric similarity, which the
                               # scale transfer tests (docs/scale_transfer.md)

# The DEM check of the dynamic traction model (paper eq. 4, issue 11; docs/track-check.md): a
# track segment of n shoes (n b nearest contact_length_mm) slides over a bed at the slip speed;
# every period the rear shoe leaves and a new one enters at the front. Its traction series is set
# beside eq. 4 from the same lambda's fitted law at the model's contact (L = n b).
track_check:
  lambdas: [0.4, 0.62, 1.4]    # each one of grouser.lambdas: the extremes and Kunlong 500's
  slips: [0.1, 0.3]
  contact_length_mm: 60.0      # model scale; as long as the grouser scene's plate, so that a
                               # small pitch has as many discs under the track as a large one
  steady_periods: 8            # periods recorded after the start-up (the first n periods,
                               # while the initial shoes leave); or one per lambda above:
                               # [8, 20, 8] shows 0.62's weak cycle at draft (docs/track-check.md)
  margin_pitches: 1            # free bed behind the track's start and ahead of its end
  records_per_period: 32
  periods_per_job: 6           # null: a case's periods in one DEM job; n: jobs of n periods, each
                               # going on from the saved state of the one before (a slow preset
                               # whose run would outlast dem_run.timeout_min)
  off_track_drag_time_ms: null # a viscous drag on the discs ahead of and behind the track (null:
                               # none; a preset may set its own): undamped, it keeps them on the
                               # free surface (docs/track-check.md)

dem_run:
  threads: 1
  timeout_min: 240             # wall clock per DEM job: the slowest, a grouser shear at paper
                               # fidelity, takes 57-75 CPU-min (up to 2 h 6 min of wall time
                               # while sharing the 2 cores)
  normal_stress_tolerance: 0.05

# The speed-accuracy study (snakemake -j2 fidelity, issue 8): the reference scenes over a ladder
# of each knob (the others at base_preset's levels), seed replicates of the direct shear at every
# particle size, and each preset as a whole. Ladders and presets go coarse to fine: the last
# level is the reference that the others' errors are measured against.
fidelity_study:
  base_preset: draft
  direct_shear_normal_stress_kpa: 50
  grouser_lambda: 0.6
  ladders:
    radius_scale: [2.5, 2.0, 1.5, 1.0]
    shear_speed_m_s: [0.4, 0.2, 0.1, 0.05]
    local_damping: [0.4, 0.2, 0.1]
    timestep_safety: [0.8, 0.5, 0.25]
    precision: [double, longdouble]
  packing_seeds: [1, 2, 3]
  presets: [draft, slow_draft, standard, paper]
  error_budget_relative: 0.10

# The convergence study (snakemake -j2 convergence, issue 27; docs/convergence.md): direct shear
# and the grouser scene over a ladder of shear speeds (at shear_local_damping) and a ladder of
# damping levels (at damping_ladder_speed_m_s), every rung on every packing seed, all with
# base_preset's discs, shear distance and record interval and a ramped start. Each run's
# summary is a record in validation/convergence/runs (tracked): a rerun runs only what has none.
convergence:
  base_preset: draft
  direct_shear_normal_stresses_kpa: [null, 25, 100]   # null: the grouser scenes' normal stress
  grouser_lambdas: [0.4, 0.62, 1.4]
  shear_ramp_mm: 0.5
  direct_shear_record_interval_mm: null   # null: base_preset's (0.05 mm is converged there)
  grouser_record_interval_mm: 0.01        # the grouser curve's brittle early peak wants 0.01 mm
                                          # (docs/convergence.md, 2026-12-18)
  shear_local_damping: 0.0      # of the speed ladder: no drag on the discs a boundary carries
  shear_speeds_m_s: [0.1, 0.05, 0.025, 0.0125, 0.00625, 0.003125]   # fastest first
  target_inertial_number: 1.0e-3   # a target case's speed ladder stops at its first speed at or below
  target_direct_shear_normal_stresses_kpa: [null]   # the cases that descend to the target (one
  target_grouser_lambdas: [0.62, 0.4]               # of each scene, lambda 0.4 too: its three rungs
                                                    # leave its q0 open); the others run 3 speeds,
                                                    # which the rate extrapolation covers
  past_target_direct_shear_normal_stresses_kpa: []  # target cases that go one speed further:
  past_target_grouser_lambdas: [0.62]               # lambda 0.62's K_omega still rises at the
                                                    # target (docs/convergence.md)
  damping_ladder: [0.2, 0.1, 0.05, 0.02, 0.0]          # most damped first
  damping_ladder_speed_m_s: 0.05
  packing_seeds: [1, 2, 3]
  extra_packing_seeds: [4, 5, 6, 7, 8]  # on the speed ladder's rungs at or below the speed
  extra_seeds_from_speed_m_s: 0.0125    # beneath: the preset check holds a rung to its case's
                                        # slowest rung's seed scatter, which three seeds estimate
                                        # poorly; on eight a converged speed passes 4 times in 5
                                        # ([] and null: none; docs/convergence.md, session 21)

# Automatic calibration (snakemake -j2 calibrate, issue 7): a search (a Gaussian-process model
# or scipy's trust-region least squares) on the c and phi errors over the searched dem_soil
# keys, explored at explore_fidelity, the best candidates
# confirmed (and refined) at the study's fidelity. The best set goes to
# results/calibrate/calibrated_dem_soil.yaml, which the study then uses (use_calibrated).
calibrate:
  parameters:
    bond_strength_kpa: [10.0, 35.0]
    contact_friction: [0.0, 0.05]
  search: gaussian_process      # or trust_region; on 12 real draft trials each the Gaussian
                                # process came twice as close to the goal (docs/calibration.md)
  explore_fidelity: draft
  confirm_fidelity: null        # null: the study's fidelity
  explore_trials: 12
  confirm_candidates: 2
  confirm_trials: 16            # trials at the confirm fidelity (quasi_static: about 40 CPU-min each)
  finite_difference_step: 0.1
  cohesion_tolerance: 0.05
  friction_angle_tolerance_deg: 0.5
  use_calibrated: true
  parallel_runs: 2              # DEM runs of a trial at once (the job's threads)
  packing_seeds: null           # a trial's packings at every normal stress; null: direct_shear's
  normal_stresses_kpa: [null, 25, 50, 75, 100]  # a trial's stresses, kPa (null alone:
                                # direct_shear's; a null among them: the grouser scenes' 3.6 kPa,
                                # where the vehicle works, as issue 29 asks the set to hold too)
  resolve_runs: 500             # DEM runs the best confirmed set may add (more packings, most at
                                # the lowest and highest stresses) until its verdict stands at two
                                # standard errors, if it may be within the goal; 0: no such stage.
                                # At quasi_static a set on target takes some 180 runs, 14 CPU-h
                                # (benchmarks/calibration_table.py --report design): runs.csv keeps
                                # each run, so the stage accumulates from session to session
