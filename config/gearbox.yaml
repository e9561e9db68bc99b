# Parameters of planet_gear_ros modal_node (ROS 2 params-file format).
# Generated from the schema of the model formulation:
#   python -m planet_gear_ros config > config/gearbox.yaml
# Defaults reproduce Table 1 of Pust, Pesek, Radolfova. planet_mass and
# ring_inertia differ from the printed 42 kg and 200 kg*m^2: only 40 kg
# and 20 kg*m^2 reproduce the table (sqrt((kc + 2 kr)/m2)/2pi = 1779.4 Hz
# and sqrt((k1 + k2 + kc)/m2)/2pi = 2869.2 Hz need m2 = 40 kg; a thin
# 250 kg ring of radius 0.3 m has 22.5 kg*m^2, not 200).
/**:
  ros__parameters:
    # number of planets on the fixed carrier; symbol N; range [1, 32]
    planet_count: 4
    # angular position of each planet on the carrier circle, counter-clockwise from the x axis; empty = equally spaced, planet 1 at 90 deg, numbered clockwise as in the paper; symbol psi_i; unit deg; range [-360, 360]
    planet_angles_deg: []
    # tangential ring-planet mesh stiffness; symbol k1; unit N/m; range [0, 1e+13]
    ring_mesh_stiffness: 4000000000.0
    # tangential sun-planet mesh stiffness; symbol k2; unit N/m; range [0, 1e+13]
    sun_mesh_stiffness: 4000000000.0
    # radial mesh stiffness of both meshes (negative, eq. 2); used when mesh_force is 0; symbol kr; unit N/m; range [-1e+12, 1e+12]
    radial_mesh_stiffness: -40000.0
    # normal contact force of each mesh along its line of action (the F of eq. 2); > 0 derives the radial stiffness of each mesh from eq. 2 instead of radial_mesh_stiffness; symbol F; unit N; range [0, 1e+09]
    mesh_force: 0.0
    # pressure angle of both meshes, used with mesh_force; symbol alpha; unit deg; range [1, 60]
    pressure_angle_deg: 20.0
    # stiffness of each flexible planet pin, both translations; symbol kc; unit N/m; range [0, 1e+13]
    pin_stiffness: 5000000000.0
    # stiffness of the sun support, both translations; 0 = floating sun; symbol k3; unit N/m; range [0, 1e+13]
    sun_support_stiffness: 0.0
    # pitch radius of the ring; symbol r1; unit m; range [0.0001, 10]
    ring_radius: 0.3
    # pitch radius of a planet; symbol r2; unit m; range [0.0001, 10]
    planet_radius: 0.12
    # pitch radius of the sun; symbol r3; unit m; range [0.0001, 10]
    sun_radius: 0.06
    # mass of a planet (paper prints 42 kg; 40 kg reproduces Table 1); symbol m2; unit kg; range [1e-06, 1e+06]
    planet_mass: 40.0
    # mass of the sun; symbol m3; unit kg; range [1e-06, 1e+06]
    sun_mass: 25.0
    # moment of inertia of the ring (paper prints 200 kg*m^2; 20 reproduces Table 1); symbol Theta1; unit kg*m^2; range [1e-09, 1e+06]
    ring_inertia: 20.0
    # moment of inertia of a planet; symbol Theta2; unit kg*m^2; range [1e-09, 1e+06]
    planet_inertia: 0.5
    # moment of inertia of the sun; symbol Theta3; unit kg*m^2; range [1e-09, 1e+06]
    sun_inertia: 0.05
    # model formulation, fixed at startup: pust_pesek_radolfova, lin_parker
    model: pust_pesek_radolfova
    # modal damping ratio of every mode; symbol zeta; range [0, 0.99]
    modal_damping_ratio: 0.02
    # sample rate of simulated responses; 0 = 20 x the highest natural frequency; symbol f_s; unit Hz; range [0, 1e+07]
    response_sample_rate_hz: 0.0
    # length of a simulated response; 0 = five decay times of the lowest vibrating mode, at most 2e7 samples; symbol T; unit s; range [0, 3600]
    response_duration_s: 0.0
    # what starts the simulated free vibration: all_modes (every vibrating mode displaced), mode K (only mode K, numbered as in the spectrum table, to watch one mode) or impulse DOF (unit velocity of one DOF, e.g. impulse y2_1)
    response_excitation: all_modes
    # number of teeth of the sun (defaults per model fit its pitch radii at one module: the paper's 0.06 m is 20 teeth at 6 mm); symbol z_s; range [1, 10000]
    sun_teeth: 20
    # number of teeth of each planet (the paper's: 40 at 6 mm, 0.12 m); symbol z_p; range [1, 10000]
    planet_teeth: 40
    # number of teeth of the ring (the paper's: 100 at 6 mm, 0.30 m); symbol z_r; range [1, 10000]
    ring_teeth: 100
    # member held at rest: sun, carrier or ring (default per model: the paper's fixed carrier; the ring where the carrier turns)
    held_member: carrier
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
    input_torque: 10000.0
    # read-only, set by model: the column order of the topic frequency_sensitivities (the continuous gearbox parameters of the model)
    sensitivity_parameters: [ring_mesh_stiffness, sun_mesh_stiffness, radial_mesh_stiffness, mesh_force, pressure_angle_deg, pin_stiffness, sun_support_stiffness, ring_radius, planet_radius, sun_radius, planet_mass, sun_mass, ring_inertia, planet_inertia, sun_inertia]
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
