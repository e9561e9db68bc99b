# Parameters of planet_gear_ros modal_node (ROS 2 params-file format).
# Generated from the schema of the model formulation:
#   python -m planet_gear_ros config --set model=lin_parker > config/lin_parker_1999.yaml
# Defaults: the example system of Lin & Parker (1999), Table 1, with
# N = 4 (their Table 2 lists N = 3, 4, 5). The radii turn u = r theta into
# angles, size the drawing and give the pitch radii (module check of the
# tooth counts; the papers give none: 27 / 35 / 97 fit the radii at one
# module of 2.85 mm). Coordinates are in the carrier frame.
/**:
  ros__parameters:
    # number of planets on the rotating carrier; symbol N; range [1, 32]
    planet_count: 4
    # angular position of each planet on the carrier circle, counter-clockwise from the x axis; empty = equally spaced, planet 1 on the x axis, numbered counter-clockwise (Lin & Parker; the Pust model starts at 90 deg and numbers clockwise); symbol psi_i; unit deg; range [-360, 360]
    planet_angles_deg: []
    # mass of the carrier; symbol m_c; unit kg; range [1e-06, 1e+06]
    carrier_mass: 5.43
    # moment of inertia of the carrier divided by the radius of the planet centres squared; symbol I_c/r_c^2; unit kg; range [1e-06, 1e+06]
    carrier_inertia_over_r2: 6.29
    # mass of the ring; symbol m_r; unit kg; range [1e-06, 1e+06]
    ring_mass: 2.35
    # moment of inertia of the ring divided by its base radius squared; symbol I_r/r_r^2; unit kg; range [1e-06, 1e+06]
    ring_inertia_over_r2: 3.0
    # mass of the sun; symbol m_s; unit kg; range [1e-06, 1e+06]
    sun_mass: 0.4
    # moment of inertia of the sun divided by its base radius squared; symbol I_s/r_s^2; unit kg; range [1e-06, 1e+06]
    sun_inertia_over_r2: 0.39
    # mass of each planet; symbol m_p; unit kg; range [1e-06, 1e+06]
    planet_mass: 0.66
    # moment of inertia of each planet divided by its base radius squared; symbol I_p/r_p^2; unit kg; range [1e-06, 1e+06]
    planet_inertia_over_r2: 0.61
    # sun-planet mesh stiffness along the line of action; symbol k_sp; unit N/m; range [0, 1e+13]
    sun_mesh_stiffness: 500000000.0
    # ring-planet mesh stiffness along the line of action; symbol k_rp; unit N/m; range [0, 1e+13]
    ring_mesh_stiffness: 500000000.0
    # pressure angle of the sun-planet meshes; symbol alpha_s; unit deg; range [0, 60]
    sun_pressure_angle_deg: 24.6
    # pressure angle of the ring-planet meshes; symbol alpha_r; unit deg; range [0, 60]
    ring_pressure_angle_deg: 24.6
    # stiffness of each planet bearing on the carrier, radial and tangential; symbol k_p; unit N/m; range [0, 1e+13]
    planet_bearing_stiffness: 100000000.0
    # translational stiffness of the carrier bearing, both directions; symbol k_c; unit N/m; range [0, 1e+13]
    carrier_bearing_stiffness: 100000000.0
    # translational stiffness of the ring support, both directions; symbol k_r; unit N/m; range [0, 1e+13]
    ring_bearing_stiffness: 100000000.0
    # translational stiffness of the sun bearing, both directions; symbol k_s; unit N/m; range [0, 1e+13]
    sun_bearing_stiffness: 100000000.0
    # torsional support of the carrier, torque per rad / carrier_radius^2; 0 = free; symbol k_cu; unit N/m; range [0, 1e+13]
    carrier_torsional_stiffness: 0.0
    # torsional support of the ring, torque per rad / ring_base_radius^2; symbol k_ru; unit N/m; range [0, 1e+13]
    ring_torsional_stiffness: 1000000000.0
    # torsional support of the sun, torque per rad / sun_base_radius^2; 0 = free; symbol k_su; unit N/m; range [0, 1e+13]
    sun_torsional_stiffness: 0.0
    # radius of the circle of planet centres; turns u = r theta into an angle, sizes the drawing and gives the pitch radii for the module check of the tooth counts (M and K take I/r^2 directly); symbol r_c; unit m; range [0.0001, 10]
    carrier_radius: 0.0884
    # base radius of the sun; turns u = r theta into an angle, sizes the drawing and gives the pitch radii for the module check of the tooth counts (M and K take I/r^2 directly); symbol r_s; unit m; range [0.0001, 10]
    sun_base_radius: 0.0387
    # base radius of a planet; turns u = r theta into an angle, sizes the drawing and gives the pitch radii for the module check of the tooth counts (M and K take I/r^2 directly); symbol r_p; unit m; range [0.0001, 10]
    planet_base_radius: 0.05015
    # base radius of the ring (> planet_base_radius); turns u = r theta into an angle, sizes the drawing and gives the pitch radii for the module check of the tooth counts (M and K take I/r^2 directly); symbol r_r; unit m; range [0.0001, 10]
    ring_base_radius: 0.1375
    # carrier speed: the spectrum at this speed includes the gyroscopic and centripetal terms of the rotating frame (Cooley & Parker); modes, responses and sweeps are at rest; symbol Omega_c; unit rad/s; range [-100000, 100000]
    carrier_speed: 0.0
    # model formulation, fixed at startup: pust_pesek_radolfova, lin_parker
    model: lin_parker
    # modal damping ratio of every mode; symbol zeta; range [0, 0.99]
    modal_damping_ratio: 0.02
    # sample rate of simulated responses; 0 = 20 x the highest natural frequency; symbol f_s; unit Hz; range [0, 1e+07]
    response_sample_rate_hz: 0.0
    # length of a simulated response; 0 = five decay times of the lowest vibrating mode, at most 2e7 samples; symbol T; unit s; range [0, 3600]
    response_duration_s: 0.0
    # what starts the simulated free vibration: all_modes (every vibrating mode displaced), mode K (only mode K, numbered as in the spectrum table, to watch one mode) or impulse DOF (unit velocity of one DOF, e.g. impulse y2_1)
    response_excitation: all_modes
    # number of teeth of the sun (defaults per model fit its pitch radii at one module: the paper's 0.06 m is 20 teeth at 6 mm); symbol z_s; range [1, 10000]
    sun_teeth: 27
    # number of teeth of each planet (the paper's: 40 at 6 mm, 0.12 m); symbol z_p; range [1, 10000]
    planet_teeth: 35
    # number of teeth of the ring (the paper's: 100 at 6 mm, 0.30 m); symbol z_r; range [1, 10000]
    ring_teeth: 97
    # member held at rest: sun, carrier or ring (default per model: the paper's fixed carrier; the ring where the carrier turns)
    held_member: ring
    # member whose speed input_speed / joint_states report: sun, carrier or ring
    driven_member: sun
    # highest speed of the driven member (default 6000 rpm); critical speeds are sought in [0, this], faster speed messages are rejected; symbol Omega_max; unit rad/s; range [1e-06, 100000]
    max_input_speed: 628.3185307179587
    # lowest speed of the driven member in steady operation (0: from standstill); [this, max_input_speed] is the operating range, shaded in the Campbell diagram: the critical speeds below it are passed in run-up only; symbol Omega_op; unit rad/s; range [0, 100000]
    min_operating_speed: 0.0
    # harmonics 1..K of the mesh frequency that are checked; symbol K; range [1, 50]
    mesh_harmonics: 3
    # speeds sampled on [0, max_input_speed] for the Campbell diagram and for critical speeds of speed-dependent models; symbol S; range [2, 10000]
    campbell_speed_count: 50
    # the resonance status turns STALE when no speed arrived for this long; unit s; range [0.001, 3600]
    speed_timeout: 1.0
    # joint of joint_states whose velocity is the driven member's speed; empty = joint_states is ignored
    speed_joint_name: ''
    # separation margin below which the status is WARN (API 617 / 613: 10 %); unit %; range [0, 1000]
    margin_warn_percent: 10.0
    # separation margin below which the status is ERROR; unit %; range [0, 1000]
    margin_error_percent: 5.0
    # deadband of the status: a WARN or ERROR clears only once the margin exceeds its threshold by this many points; unit %; range [0, 100]
    margin_hysteresis_percent: 1.0
    # hardware_id of the resonance status on /diagnostics; empty = the node's fully qualified name (e.g. /rig1/modal_node), distinct per rig
    diagnostic_hardware_id: ''
    # peak static transmission error of each sun-planet mesh along its line of action, one value per mesh harmonic 1, 2, ... (at least one, at most 50; harmonics past the list have none, values past mesh_harmonics are not used); drives the forced response (response, runup); symbol e_s,l; unit um; range [0, 10000]
    sun_mesh_te_um: [2.0, 0.6, 0.2]
    # peak static transmission error of each ring-planet mesh, one value per mesh harmonic 1, 2, ... as sun_mesh_te_um; symbol e_r,l; unit um; range [0, 10000]
    ring_mesh_te_um: [2.0, 0.6, 0.2]
    # lag of the ring-planet mesh behind the sun-planet mesh of the same planet, in mesh cycles (Parker & Lin 2004: set by the tooth geometry); symbol gamma_rs; unit cycles; range [0, 1]
    ring_mesh_phase: 0.0
    # static torque on the driven member: gives the static mesh forces (equal load sharing) and with them the dynamic factor; 0 = no factor; symbol T_in; unit N*m; range [0, 1e+08]
    input_torque: 500.0
    # read-only, set by model: the column order of the topic frequency_sensitivities (the continuous gearbox parameters of the model)
    sensitivity_parameters: [carrier_mass, carrier_inertia_over_r2, ring_mass, ring_inertia_over_r2, sun_mass, sun_inertia_over_r2, planet_mass, planet_inertia_over_r2, sun_mesh_stiffness, ring_mesh_stiffness, sun_pressure_angle_deg, ring_pressure_angle_deg, planet_bearing_stiffness, carrier_bearing_stiffness, ring_bearing_stiffness, sun_bearing_stiffness, carrier_torsional_stiffness, ring_torsional_stiffness, sun_torsional_stiffness, carrier_radius, sun_base_radius, planet_base_radius, ring_base_radius]
    # parameters fitted to the frequencies received on measured_frequencies, names of sensitivity_parameters; empty = no fitting
    fit_parameters: []
    # make the values of each fit the next revision, as if they had been set
    fit_apply: false
    # write a Rerun recording to this .rrd file, a name inside rerun_recording_dir; empty = none
    rerun_recording_path: ''
    # stream to a running Rerun viewer at this gRPC url, e.g. rerun+http://127.0.0.1:9876/proxy; loopback hosts only unless rerun_allow_remote_url; empty = none
    rerun_url: ''
    # start a local Rerun viewer and stream to it
    rerun_spawn: false
    # read-only: the only directory recordings are written to; rerun_recording_path is a file name inside it; empty = recordings under the ROS home ($ROS_HOME, else ~/.ros)
    rerun_recording_dir: ''
    # read-only: let rerun_recording_path name an existing Rerun recording (overwritten); other existing files are never overwritten
    rerun_recording_overwrite: false
    # read-only: most bytes one recording file may hold (1 MB = 1e6 bytes); at it the file is finalised and recording stops until rerun_recording_path changes; unit MB; range [0.01, 1e+07]
    rerun_recording_max_mb: 1024.0
    # read-only: most bytes the files directly in rerun_recording_dir may hold together; no recording starts or grows past it; unit MB; range [0.01, 1e+08]
    rerun_recording_dir_max_mb: 10240.0
    # read-only: let rerun_url name a host that is not loopback (127.0.0.0/8, ::1, localhost)
    rerun_allow_remote_url: false
    # transmission error of planet n's sun and ring meshes as a multiple of the nominal (sun_mesh_te_um, ring_mesh_te_um), one value per planet; missing values = 1 (so [] is the nominal gearbox); a faulty planet > 1; symbol s_n; range [0, 1000]
    planet_te_scale: []
    # position of the virtual transducer on the held member (the housing), counter-clockwise from the x axis like the planet angles; symbol theta_s; unit deg; range [-360, 360]
    sensor_angle_deg: 0.0
    # direction the transducer measures: radial or tangential (counter-clockwise)
    sensor_direction: radial
    # what the transducer reports: acceleration (m/s^2), velocity (m/s) or displacement (m)
    sensor_quantity: acceleration
    # shape of the transfer-path window of a planet's angular distance to the transducer: hann (raised cosine) or rectangular; the default is an assumption, as are the width and gain (no source found states them); symbol w
    sensor_window: hann
    # total width of the transfer-path window: a planet farther than W/2 from the transducer is not heard; must be > 0; default: heard on the near half of the ring (an assumption); symbol W; unit deg; range [0, 360]
    sensor_window_width_deg: 180.0
    # Fourier terms |m| <= M of the window kept: sidebands m f_c around each mesh harmonic (the line spectrum is exact for the truncated window); symbol M; range [1, 400]
    sensor_window_harmonics: 20
    # acceleration at the transducer per N of a planet's mesh force with the planet at the transducer (the window's peak), along the measured direction; default 0.01 = a rigid 100 kg housing (an assumption: set it from the rig); symbol g; unit m/s^2/N; range [0, 1e+06]
    sensor_transfer_gain: 0.01
    # sample rate of the synthesised transducer signal; symbol f_s; unit Hz; range [1, 1e+07]
    sensor_sample_rate_hz: 51200.0
    # length of one synthesised transducer signal (node: per update); symbol T; unit s; range [0.001, 600]
    sensor_duration_s: 1.0
    # node: most predictions per second while speeds arrive (at once on a new revision or a speed change beyond sensor_speed_change); 0 = sensor off; unit Hz; range [0, 100]
    sensor_update_hz: 2.0
    # node: relative speed change that triggers a prediction at once; range [0, 10]
    sensor_speed_change: 0.02
    # sample rate of the accelerometer chunks received on vibration (the messages do not carry it); symbol f_s; unit Hz; range [1, 1e+07]
    vibration_sample_rate_hz: 51200.0
    # planet-pass sidebands +-1..M tracked about each mesh harmonic of the vibration; below the mesh order q per reference turn; symbol M; range [0, 400]
    vibration_sidebands: 2
    # reference turns per order block of the vibration (Hann in angle, half overlapping; >= 2 keeps lines one order apart from leaking); symbol B; range [2, 10000]
    vibration_turns_per_block: 4
    # bins of input speed on [0, max_input_speed] in which the run-up averages each line's amplitude; range [2, 100000]
    vibration_speed_bins: 600
    # a chunk whose arrival is within this of where the last one ended continues it on the sample clock; later opens a gap, earlier is late; unit s; range [0, 10]
    vibration_max_jitter_s: 0.05
    # longest a chunk waits for a speed sample after its end (then the last speed is held over it); unit s; range [0, 60]
    vibration_max_wait_s: 1.0
    # most values one vibration message may hold (samples x channels); larger messages are refused unread; range [1, 1e+07]
    vibration_max_chunk_samples: 1048576
    # the status vibration vs model is WARN while a line exceeds its prediction (at least vibration_line_floor of the largest) by this factor; range [1, 1e+06]
    vibration_warn_factor: 3.0
    # share of the largest predicted line below which a prediction counts as that share (a line the model predicts as nothing, e.g. a faulty planet's sideband, is compared with it); range [0, 1]
    vibration_line_floor: 0.01
    # the run-up identification runs at most this often while blocks arrive; unit s; range [0.1, 3600]
    vibration_identify_period_s: 1.0
    # least prominence of a resonance peak, as a share of the largest line of its channel; range [1e-06, 0.999]
    vibration_prominence: 0.05
    # fit fit_parameters to the natural frequencies identified from the vibration run-up, weighted by their uncertainty, each time they change
    fit_from_runup: false
