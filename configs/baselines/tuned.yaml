generated_by:
- 'python scripts/tune_baselines.py (run in three parts on a shared machine: --families clipped_lqr for
  every task, then the other families for SeatDamper, CabDampers, FifthWheelDamper, then for AllDampers;
  the same result as one run)'
- python scripts/tune_baselines.py --families clipped_iso_lqr adaptive_iso_lqr --tasks SeatDamper AllDampers
  --passes 2 (2026-12-15; written to a copy of this file while other runs shared the machine)
- python scripts/tune_baselines.py --families clipped_iso_lqr adaptive_iso_lqr --tasks CabDampers FifthWheelDamper
  --passes 1 (2026-12-15; written to a copy of this file while other runs shared the machine, then merged)
- python scripts/tune_baselines.py --families preview_iso_lqr --tasks SeatDamperPreview AllDampersPreview
  --passes 2 (2026-12-15; written to a copy of this file, then copied here)
- 'python scripts/fleet_classical_study.py tune ... then record (issue 21: the sensor families SeatDamper/skyhook_sensor,
  SeatDamper/lqg_iso, SeatDamper/adaptive_lqg_iso, AllDampers/skyhook_sensor, AllDampers/lqg_iso, AllDampers/adaptive_lqg_iso
  on training vehicles and validation roads)'
- 'python scripts/fleet_classical_study.py tune ... then record (issue 21: the fleet-tuned families SeatDamper/fleet_iso_lqr,
  SeatDamper/fleet_lqg_iso, AllDampers/fleet_iso_lqr, AllDampers/fleet_lqg_iso on training vehicles and
  validation roads)'
- 'python scripts/fleet_classical_study.py tune ... then record (issue 21: the fleet-tuned families SeatDamper/receding_lqg_iso
  on training vehicles and validation roads)'
- 'python scripts/fleet_classical_study.py tune ... then record (issue 21: the fleet-tuned families SeatDamper/receding_lqg_iso
  on training vehicles and validation roads)'
date: '2026-12-15'
method: coordinate descent on validation roads (agents/tuning.py); objective = mean ratio of the task's
  target metric to passive
tasks:
  SeatDamper:
    target_metric: a_wz_m_s2
    episodes: 30
    episode_s: 20.0
    seeds:
    - 500000
    - 500001
    - 500002
    - 500003
    - 500004
    - 500005
    - 500006
    - 500007
    - 500008
    - 500009
    - 500010
    - 500011
    - 500012
    - 500013
    - 500014
    - 500015
    - 500016
    - 500017
    - 500018
    - 500019
    - 500020
    - 500021
    - 500022
    - 500023
    - 500024
    - 500025
    - 500026
    - 500027
    - 500028
    - 500029
    passive_target_mean: 0.37763501109324715
    controllers:
      passive_best:
        params:
          c_N_s_per_m:
          - 894.4271909999161
        objective: 0.8989861375068136
        ratio_to_passive: 0.8989861375068136
        exceedance: 0.0017250000000000002
        evaluations: 8
      skyhook_on_off:
        params:
          c_off_N_s_per_m:
          - 200.0
        objective: 1.320807349391703
        ratio_to_passive: 1.320807349391703
        exceedance: 0.0009383333333333333
        evaluations: 7
      skyhook_continuous:
        params:
          c_sky_N_s_per_m:
          - 1473.6125994561548
        objective: 0.7318249435648817
        ratio_to_passive: 0.7318249435648817
        exceedance: 0.004213333333333334
        evaluations: 8
      groundhook:
        params:
          c_ground_N_s_per_m:
          - 4000.0
        objective: 3.8383775754917893
        ratio_to_passive: 1.9487109088251227
        exceedance: 0.009448333333333333
        evaluations: 8
      hybrid:
        params:
          alpha: 1.0
          c_h_N_s_per_m:
          - 1473.6125994561548
        objective: 0.7318249435648817
        ratio_to_passive: 0.7318249435648817
        exceedance: 0.004213333333333334
        evaluations: 24
      add:
        params:
          c_off_N_s_per_m:
          - 542.8835233189814
        objective: 0.7871713171690492
        ratio_to_passive: 0.7871713171690492
        exceedance: 0.0037749999999999997
        evaluations: 7
      mixed_sh_add:
        params:
          alpha_switch_rad_s: 3.141592653589793
          c_off_N_s_per_m:
          - 200.0
        objective: 0.7644426269706187
        ratio_to_passive: 0.7644426269706187
        exceedance: 0.0044533333333333334
        evaluations: 13
      clipped_lqr:
        params:
          rho: 3.1622776601683795
          q_stroke: 0.1
          w_x: 1.0
        objective: 0.6633200426207105
        ratio_to_passive: 0.6633200426207105
        exceedance: 0.004951666666666666
        evaluations: 25
      clipped_iso_lqr:
        params:
          rho: 0.3
          q_stroke:
          - 0.1
          w_x: 1.0
          road_pole_hz: 0.02
        objective: 0.6034442056868958
        ratio_to_passive: 0.6034442056868958
        exceedance: 0.0037583333333333336
        exceedance_limit: 0.004
        evaluations: 65
      adaptive_iso_lqr:
        params:
          rho: 0.001
          q_stroke:
          - 0.05
          w_x: 1.0
          road_pole_hz: 0.02
          q_stroke_gain: 0.3
        objective: 0.5817610862659313
        ratio_to_passive: 0.5817610862659313
        exceedance: 0.003781666666666667
        exceedance_limit: 0.004
        evaluations: 75
      skyhook_sensor:
        params:
          alpha: 0.9
          c_h_N_s_per_m:
          - 1473.6125994561548
          integrator_hz: 0.3
          end_stop: 0.7
        objective: 0.9062782492279261
        ratio_to_passive: 0.9062782492279261
        exceedance: 0.0034866666666666666
        exceedance_limit: 0.004
        evaluations: 16
        tuned_on:
          vehicles: fleet_train
          roads: validation
          seeds:
          - 500000
          - 500001
          - 500002
          - 500003
          - 500004
          - 500005
          - 500006
          - 500007
          - 500008
          - 500009
          - 500010
          - 500011
          - 500012
          - 500013
          - 500014
          - 500015
          - 500016
          - 500017
          - 500018
          - 500019
          - 500020
          - 500021
          - 500022
          - 500023
          - 500024
          - 500025
          - 500026
          - 500027
          - 500028
          - 500029
          sensor_noise: datasheet (ride_env_agents.evaluation.SENSORS)
          commands:
          - python scripts/fleet_classical_study.py tune --task SeatDamper --family skyhook_sensor --episodes
            30
      lqg_iso:
        params:
          rho: 0.3
          q_stroke:
          - 0.2
          w_x: 1.0
          road_pole_hz: 0.02
          model_noise_m_s: 0.003
          end_stop: 0.8
        objective: 0.7522093755554133
        ratio_to_passive: 0.7522093755554133
        exceedance: 0.003726666666666666
        exceedance_limit: 0.004
        evaluations: 13
        tuned_on:
          vehicles: fleet_train
          roads: validation
          seeds:
          - 500000
          - 500001
          - 500002
          - 500003
          - 500004
          - 500005
          - 500006
          - 500007
          - 500008
          - 500009
          - 500010
          - 500011
          - 500012
          - 500013
          - 500014
          - 500015
          - 500016
          - 500017
          - 500018
          - 500019
          - 500020
          - 500021
          - 500022
          - 500023
          - 500024
          - 500025
          - 500026
          - 500027
          - 500028
          - 500029
          sensor_noise: datasheet (ride_env_agents.evaluation.SENSORS)
          commands:
          - python scripts/fleet_classical_study.py tune --task SeatDamper --family lqg_iso --episodes
            30
      adaptive_lqg_iso:
        params:
          rho: 0.001
          q_stroke:
          - 0.1
          w_x: 1.0
          road_pole_hz: 0.02
          q_stroke_gain: 0.3
          model_noise_m_s: 0.01
          end_stop: 0.8
        objective: 0.7306896241404147
        ratio_to_passive: 0.7306896241404147
        exceedance: 0.0036450000000000002
        exceedance_limit: 0.004
        evaluations: 15
        tuned_on:
          vehicles: fleet_train
          roads: validation
          seeds:
          - 500000
          - 500001
          - 500002
          - 500003
          - 500004
          - 500005
          - 500006
          - 500007
          - 500008
          - 500009
          - 500010
          - 500011
          - 500012
          - 500013
          - 500014
          - 500015
          - 500016
          - 500017
          - 500018
          - 500019
          - 500020
          - 500021
          - 500022
          - 500023
          - 500024
          - 500025
          - 500026
          - 500027
          - 500028
          - 500029
          sensor_noise: datasheet (ride_env_agents.evaluation.SENSORS)
          commands:
          - python scripts/fleet_classical_study.py tune --task SeatDamper --family adaptive_lqg_iso --episodes
            30
      fleet_iso_lqr:
        params:
          rho: 0.003
          q_stroke:
          - 0.05
          w_x: 1.0
          road_pole_hz: 0.02
          q_stroke_gain: 2.0
        objective: 0.6629084659201802
        ratio_to_passive: 0.6629084659201802
        exceedance: 0.0034116666666666666
        exceedance_limit: 0.004
        evaluations: 14
        tuned_on:
          vehicles: fleet_train
          roads: validation
          seeds:
          - 500000
          - 500001
          - 500002
          - 500003
          - 500004
          - 500005
          - 500006
          - 500007
          - 500008
          - 500009
          - 500010
          - 500011
          - 500012
          - 500013
          - 500014
          - 500015
          - 500016
          - 500017
          - 500018
          - 500019
          - 500020
          - 500021
          - 500022
          - 500023
          - 500024
          - 500025
          - 500026
          - 500027
          - 500028
          - 500029
          - 500030
          - 500031
          - 500032
          - 500033
          - 500034
          - 500035
          - 500036
          - 500037
          - 500038
          - 500039
          - 500040
          - 500041
          - 500042
          - 500043
          - 500044
          - 500045
          - 500046
          - 500047
          - 500048
          - 500049
          - 500050
          - 500051
          - 500052
          - 500053
          - 500054
          - 500055
          - 500056
          - 500057
          - 500058
          - 500059
          sensor_noise: none (full state)
          commands:
          - python scripts/fleet_classical_study.py tune --task SeatDamper --family fleet_iso_lqr --episodes
            60
        validation_check:
          fleet: fleet_validation
          seeds:
          - 500060
          - 500061
          - 500062
          - 500063
          - 500064
          - 500065
          - 500066
          - 500067
          - 500068
          - 500069
          - 500070
          - 500071
          - 500072
          - 500073
          - 500074
          - 500075
          - 500076
          - 500077
          - 500078
          - 500079
          - 500080
          - 500081
          - 500082
          - 500083
          - 500084
          - 500085
          - 500086
          - 500087
          - 500088
          - 500089
          - 500090
          - 500091
          - 500092
          - 500093
          - 500094
          - 500095
          - 500096
          - 500097
          - 500098
          - 500099
          - 500100
          - 500101
          - 500102
          - 500103
          - 500104
          - 500105
          - 500106
          - 500107
          - 500108
          - 500109
          - 500110
          - 500111
          - 500112
          - 500113
          - 500114
          - 500115
          - 500116
          - 500117
          - 500118
          - 500119
          ratio_to_passive: 0.6622299297346317
          exceedance: 0.0023175
      fleet_lqg_iso:
        params:
          rho: 0.001
          q_stroke:
          - 0.05
          w_x: 1.0
          road_pole_hz: 0.02
          q_stroke_gain: 0.1
          model_noise_m_s: 0.003
          usage_gain: 2500.0
          usage_power: 3.0
          noise_floor: 0.02
          rate_pole_hz: 2.0
        objective: 0.6631613822070939
        ratio_to_passive: 0.6631613822070939
        exceedance: 0.0036291666666666673
        exceedance_limit: 0.004
        evaluations: 14
        tuned_on:
          vehicles: fleet_train
          roads: validation
          seeds:
          - 500000
          - 500001
          - 500002
          - 500003
          - 500004
          - 500005
          - 500006
          - 500007
          - 500008
          - 500009
          - 500010
          - 500011
          - 500012
          - 500013
          - 500014
          - 500015
          - 500016
          - 500017
          - 500018
          - 500019
          - 500020
          - 500021
          - 500022
          - 500023
          - 500024
          - 500025
          - 500026
          - 500027
          - 500028
          - 500029
          - 500030
          - 500031
          - 500032
          - 500033
          - 500034
          - 500035
          - 500036
          - 500037
          - 500038
          - 500039
          - 500040
          - 500041
          - 500042
          - 500043
          - 500044
          - 500045
          - 500046
          - 500047
          - 500048
          - 500049
          - 500050
          - 500051
          - 500052
          - 500053
          - 500054
          - 500055
          - 500056
          - 500057
          - 500058
          - 500059
          sensor_noise: datasheet (ride_env_agents.evaluation.SENSORS)
          commands:
          - python scripts/fleet_classical_study.py tune --task SeatDamper --family fleet_lqg_iso --episodes
            60
        validation_check:
          fleet: fleet_validation
          seeds:
          - 500060
          - 500061
          - 500062
          - 500063
          - 500064
          - 500065
          - 500066
          - 500067
          - 500068
          - 500069
          - 500070
          - 500071
          - 500072
          - 500073
          - 500074
          - 500075
          - 500076
          - 500077
          - 500078
          - 500079
          - 500080
          - 500081
          - 500082
          - 500083
          - 500084
          - 500085
          - 500086
          - 500087
          - 500088
          - 500089
          - 500090
          - 500091
          - 500092
          - 500093
          - 500094
          - 500095
          - 500096
          - 500097
          - 500098
          - 500099
          - 500100
          - 500101
          - 500102
          - 500103
          - 500104
          - 500105
          - 500106
          - 500107
          - 500108
          - 500109
          - 500110
          - 500111
          - 500112
          - 500113
          - 500114
          - 500115
          - 500116
          - 500117
          - 500118
          - 500119
          ratio_to_passive: 0.6609904598541707
          exceedance: 0.0037775
      receding_lqg_iso:
        params:
          rho: 0.001
          q_stroke:
          - 0.016
          w_x: 1.0
          road_pole_hz: 0.02
          q_stroke_gain: 0.1
          model_noise_m_s: 0.01
          usage_gain: 4400.0
          usage_power: 3.0
          noise_floor: 0.02
          rate_pole_hz: 2.0
          horizon_steps: 6
        objective: 0.6447088498116699
        ratio_to_passive: 0.6447088498116699
        exceedance: 0.003945833333333333
        exceedance_limit: 0.004
        evaluations: 19
        tuned_on:
          vehicles: fleet_train
          roads: validation
          seeds:
          - 500000
          - 500001
          - 500002
          - 500003
          - 500004
          - 500005
          - 500006
          - 500007
          - 500008
          - 500009
          - 500010
          - 500011
          - 500012
          - 500013
          - 500014
          - 500015
          - 500016
          - 500017
          - 500018
          - 500019
          - 500020
          - 500021
          - 500022
          - 500023
          - 500024
          - 500025
          - 500026
          - 500027
          - 500028
          - 500029
          - 500030
          - 500031
          - 500032
          - 500033
          - 500034
          - 500035
          - 500036
          - 500037
          - 500038
          - 500039
          - 500040
          - 500041
          - 500042
          - 500043
          - 500044
          - 500045
          - 500046
          - 500047
          - 500048
          - 500049
          - 500050
          - 500051
          - 500052
          - 500053
          - 500054
          - 500055
          - 500056
          - 500057
          - 500058
          - 500059
          sensor_noise: datasheet (ride_env_agents.evaluation.SENSORS)
          commands:
          - python scripts/fleet_classical_study.py tune --task SeatDamper --family receding_lqg_iso --episodes
            60
        validation_check:
          fleet: fleet_validation
          seeds:
          - 500060
          - 500061
          - 500062
          - 500063
          - 500064
          - 500065
          - 500066
          - 500067
          - 500068
          - 500069
          - 500070
          - 500071
          - 500072
          - 500073
          - 500074
          - 500075
          - 500076
          - 500077
          - 500078
          - 500079
          - 500080
          - 500081
          - 500082
          - 500083
          - 500084
          - 500085
          - 500086
          - 500087
          - 500088
          - 500089
          - 500090
          - 500091
          - 500092
          - 500093
          - 500094
          - 500095
          - 500096
          - 500097
          - 500098
          - 500099
          - 500100
          - 500101
          - 500102
          - 500103
          - 500104
          - 500105
          - 500106
          - 500107
          - 500108
          - 500109
          - 500110
          - 500111
          - 500112
          - 500113
          - 500114
          - 500115
          - 500116
          - 500117
          - 500118
          - 500119
          ratio_to_passive: 0.6420903454834961
          exceedance: 0.004864166666666666
    wall_clock_s: 625.4
  CabDampers:
    target_metric: a_v_m_s2
    episodes: 30
    episode_s: 20.0
    seeds:
    - 500000
    - 500001
    - 500002
    - 500003
    - 500004
    - 500005
    - 500006
    - 500007
    - 500008
    - 500009
    - 500010
    - 500011
    - 500012
    - 500013
    - 500014
    - 500015
    - 500016
    - 500017
    - 500018
    - 500019
    - 500020
    - 500021
    - 500022
    - 500023
    - 500024
    - 500025
    - 500026
    - 500027
    - 500028
    - 500029
    passive_target_mean: 0.5834234712001075
    controllers:
      passive_best:
        params:
          c_N_s_per_m:
          - 20000.0
          - 20000.0
        objective: 0.8446434476393686
        ratio_to_passive: 0.8446434476393686
        exceedance: 0.0
        evaluations: 21
      skyhook_on_off:
        params:
          c_off_N_s_per_m:
          - 20000.0
          - 12987.93798338865
        objective: 0.844570448831465
        ratio_to_passive: 0.844570448831465
        exceedance: 0.0
        evaluations: 24
      skyhook_continuous:
        params:
          c_sky_N_s_per_m:
          - 20000.0
          - 20000.0
        objective: 0.8808558690865393
        ratio_to_passive: 0.8808558690865393
        exceedance: 0.0005083333333333333
        evaluations: 21
      groundhook:
        params:
          c_ground_N_s_per_m:
          - 20000.0
          - 20000.0
        objective: 1.1481178999873272
        ratio_to_passive: 1.1481178999873272
        exceedance: 0.004965
        evaluations: 21
      hybrid:
        params:
          alpha: 0.75
          c_h_N_s_per_m:
          - 20000.0
          - 20000.0
        objective: 0.842796164578631
        ratio_to_passive: 0.842796164578631
        exceedance: 0.0
        evaluations: 37
      add:
        params:
          c_off_N_s_per_m:
          - 20000.0
          - 20000.0
        objective: 0.8446434476393686
        ratio_to_passive: 0.8446434476393686
        exceedance: 0.0
        evaluations: 24
      mixed_sh_add:
        params:
          alpha_switch_rad_s: 50.265482457436704
          c_off_N_s_per_m:
          - 20000.0
          - 20000.0
        objective: 0.8446434476393686
        ratio_to_passive: 0.8446434476393686
        exceedance: 0.0
        evaluations: 37
      clipped_lqr:
        params:
          rho: 1.0
          q_stroke: 1.0
          w_x: 2.0
        objective: 0.8553675281462191
        ratio_to_passive: 0.8553675281462191
        exceedance: 0.0
        evaluations: 33
      clipped_iso_lqr:
        params:
          rho: 0.1778279410038923
          q_stroke:
          - 0.0
          - 0.0
          w_x: 2.0
          road_pole_hz: 0.5
        objective: 0.8219969514706683
        ratio_to_passive: 0.8219969514706683
        exceedance: 5.1666666666666664e-05
        exceedance_limit: 0.004
        evaluations: 52
      adaptive_iso_lqr:
        params:
          rho: 0.1778279410038923
          q_stroke:
          - 0.0
          - 0.0
          w_x: 2.0
          road_pole_hz: 0.5
          q_stroke_gain: 0.2
        objective: 0.8219969514706683
        ratio_to_passive: 0.8219969514706683
        exceedance: 5.1666666666666664e-05
        exceedance_limit: 0.004
        evaluations: 61
    wall_clock_s: 799.3
  FifthWheelDamper:
    target_metric: a_v_m_s2
    episodes: 30
    episode_s: 20.0
    seeds:
    - 500000
    - 500001
    - 500002
    - 500003
    - 500004
    - 500005
    - 500006
    - 500007
    - 500008
    - 500009
    - 500010
    - 500011
    - 500012
    - 500013
    - 500014
    - 500015
    - 500016
    - 500017
    - 500018
    - 500019
    - 500020
    - 500021
    - 500022
    - 500023
    - 500024
    - 500025
    - 500026
    - 500027
    - 500028
    - 500029
    passive_target_mean: 0.5673694064369773
    controllers:
      passive_best:
        params:
          c_N_s_per_m:
          - 40000.0
        objective: 0.9936468151524555
        ratio_to_passive: 0.9936468151524555
        exceedance: 0.0
        evaluations: 8
      skyhook_on_off:
        params:
          c_off_N_s_per_m:
          - 24278.489240116694
        objective: 0.9936041379207381
        ratio_to_passive: 0.9936041379207381
        exceedance: 0.0
        evaluations: 7
      skyhook_continuous:
        params:
          c_sky_N_s_per_m:
          - 40000.0
        objective: 0.9943698820590728
        ratio_to_passive: 0.9943698820590728
        exceedance: 0.0
        evaluations: 8
      groundhook:
        params:
          c_ground_N_s_per_m:
          - 40000.0
        objective: 1.0052283688108898
        ratio_to_passive: 1.0052283688108898
        exceedance: 0.0002916666666666667
        evaluations: 8
      hybrid:
        params:
          alpha: 0.75
          c_h_N_s_per_m:
          - 40000.0
        objective: 0.9939663335117742
        ratio_to_passive: 0.9939663335117742
        exceedance: 0.0
        evaluations: 24
      add:
        params:
          c_off_N_s_per_m:
          - 24278.489240116694
        objective: 0.9935811245092163
        ratio_to_passive: 0.9935811245092163
        exceedance: 0.0
        evaluations: 7
      mixed_sh_add:
        params:
          alpha_switch_rad_s: 25.132741228718345
          c_off_N_s_per_m:
          - 3295.0979448841317
        objective: 0.9931667270394454
        ratio_to_passive: 0.9931667270394454
        exceedance: 0.0
        evaluations: 19
      clipped_lqr:
        params:
          rho: 0.01
          q_stroke: 0.0
          w_x: 1.0
        objective: 0.9929913346858974
        ratio_to_passive: 0.9929913346858974
        exceedance: 0.0
        evaluations: 32
      clipped_iso_lqr:
        params:
          rho: 0.01
          q_stroke:
          - 0.0
          w_x: 1.0
          road_pole_hz: 0.1
        objective: 0.9879104359603464
        ratio_to_passive: 0.9879104359603464
        exceedance: 0.0
        exceedance_limit: 0.004
        evaluations: 39
      adaptive_iso_lqr:
        params:
          rho: 0.01
          q_stroke:
          - 0.0
          w_x: 1.0
          road_pole_hz: 0.1
          q_stroke_gain: 0.2
        objective: 0.9879104359603464
        ratio_to_passive: 0.9879104359603464
        exceedance: 0.0
        exceedance_limit: 0.004
        evaluations: 48
    wall_clock_s: 391.0
  AllDampers:
    target_metric: a_v_m_s2
    episodes: 30
    episode_s: 20.0
    seeds:
    - 500000
    - 500001
    - 500002
    - 500003
    - 500004
    - 500005
    - 500006
    - 500007
    - 500008
    - 500009
    - 500010
    - 500011
    - 500012
    - 500013
    - 500014
    - 500015
    - 500016
    - 500017
    - 500018
    - 500019
    - 500020
    - 500021
    - 500022
    - 500023
    - 500024
    - 500025
    - 500026
    - 500027
    - 500028
    - 500029
    passive_target_mean: 0.5673694087935541
    controllers:
      passive_best:
        params:
          c_N_s_per_m:
          - 894.4271909999161
          - 20000.0
          - 20000.0
          - 40000.0
        objective: 0.8025873208378527
        ratio_to_passive: 0.8025873208378527
        exceedance: 0.00299
        evaluations: 53
      skyhook_on_off:
        params:
          c_off_N_s_per_m:
          - 200.0
          - 1500.0
          - 12987.93798338865
          - 40000.0
        objective: 0.9700262859762605
        ratio_to_passive: 0.9700262859762605
        exceedance: 0.0011883333333333333
        evaluations: 43
      skyhook_continuous:
        params:
          c_sky_N_s_per_m:
          - 2427.8489240116696
          - 12987.93798338865
          - 20000.0
          - 40000.0
        objective: 0.8276686953011426
        ratio_to_passive: 0.8276686953011426
        exceedance: 0.0033866666666666667
        evaluations: 47
      groundhook:
        params:
          c_ground_N_s_per_m:
          - 4000.0
          - 20000.0
          - 3556.8933044900646
          - 24278.489240116694
        objective: 6.87320185393698
        ratio_to_passive: 1.8018685206036449
        exceedance: 0.025356666666666673
        evaluations: 47
      hybrid:
        params:
          alpha: 0.9
          c_h_N_s_per_m:
          - 1473.6125994561548
          - 12987.93798338865
          - 12987.93798338865
          - 40000.0
        objective: 0.739019737766469
        ratio_to_passive: 0.739019737766469
        exceedance: 0.004651666666666667
        evaluations: 57
      add:
        params:
          c_off_N_s_per_m:
          - 542.8835233189814
          - 1500.0
          - 1500.0
          - 8944.271909999161
        objective: 2.4030078112546693
        ratio_to_passive: 1.0103411445880024
        exceedance: 0.006963333333333334
        evaluations: 43
      mixed_sh_add:
        params:
          alpha_switch_rad_s: 12.56637061435917
          c_off_N_s_per_m:
          - 200.0
          - 20000.0
          - 20000.0
          - 40000.0
        objective: 0.787699206979778
        ratio_to_passive: 0.787699206979778
        exceedance: 0.0038333333333333336
        evaluations: 61
      clipped_lqr:
        params:
          rho: 0.03162277660168379
          q_stroke: 1.0
          w_x: 0.0
        objective: 0.7905681723280169
        ratio_to_passive: 0.7905681723280169
        exceedance: 0.004938333333333334
        evaluations: 33
      clipped_iso_lqr:
        params:
          rho: 0.5623413251903491
          q_stroke:
          - 0.2
          - 1.0
          - 0.3
          - 1.0
          w_x: 2.0
          road_pole_hz: 0.1
        objective: 0.6719577829997977
        ratio_to_passive: 0.6719577829997977
        exceedance: 0.003778333333333333
        exceedance_limit: 0.004
        evaluations: 129
      adaptive_iso_lqr:
        params:
          rho: 0.0017782794100389228
          q_stroke:
          - 0.1
          - 0.05
          - 0.1
          - 0.0
          w_x: 2.0
          road_pole_hz: 0.1
          q_stroke_gain: 0.5
        objective: 0.6303973926355473
        ratio_to_passive: 0.6303973926355473
        exceedance: 0.003913333333333334
        exceedance_limit: 0.004
        evaluations: 131
      skyhook_sensor:
        params:
          alpha: 0.9
          c_h_N_s_per_m:
          - 1473.6125994561548
          - 12987.93798338865
          - 12987.93798338865
          - 40000.0
          integrator_hz: 0.1
          end_stop: 0.7
        objective: 0.8672348509132578
        ratio_to_passive: 0.8672348509132578
        exceedance: 0.0021750000000000003
        exceedance_limit: 0.004
        evaluations: 16
        tuned_on:
          vehicles: fleet_train
          roads: validation
          seeds:
          - 500000
          - 500001
          - 500002
          - 500003
          - 500004
          - 500005
          - 500006
          - 500007
          - 500008
          - 500009
          - 500010
          - 500011
          - 500012
          - 500013
          - 500014
          - 500015
          - 500016
          - 500017
          - 500018
          - 500019
          - 500020
          - 500021
          - 500022
          - 500023
          - 500024
          - 500025
          - 500026
          - 500027
          - 500028
          - 500029
          sensor_noise: datasheet (ride_env_agents.evaluation.SENSORS)
          commands:
          - python scripts/fleet_classical_study.py tune --task AllDampers --family skyhook_sensor --episodes
            30
      lqg_iso:
        params:
          rho: 0.5623413251903491
          q_stroke:
          - 0.2
          - 1.0
          - 0.3
          - 1.0
          w_x: 2.0
          road_pole_hz: 0.1
          model_noise_m_s: 0.003
          end_stop: 0.8
        objective: 0.7587706591225476
        ratio_to_passive: 0.7587706591225476
        exceedance: 0.00274
        exceedance_limit: 0.004
        evaluations: 13
        tuned_on:
          vehicles: fleet_train
          roads: validation
          seeds:
          - 500000
          - 500001
          - 500002
          - 500003
          - 500004
          - 500005
          - 500006
          - 500007
          - 500008
          - 500009
          - 500010
          - 500011
          - 500012
          - 500013
          - 500014
          - 500015
          - 500016
          - 500017
          - 500018
          - 500019
          - 500020
          - 500021
          - 500022
          - 500023
          - 500024
          - 500025
          - 500026
          - 500027
          - 500028
          - 500029
          sensor_noise: datasheet (ride_env_agents.evaluation.SENSORS)
          commands:
          - python scripts/fleet_classical_study.py tune --task AllDampers --family lqg_iso --episodes
            30
      adaptive_lqg_iso:
        params:
          rho: 0.0017782794100389228
          q_stroke:
          - 0.2
          - 0.1
          - 0.2
          - 0.0
          w_x: 2.0
          road_pole_hz: 0.1
          q_stroke_gain: 0.3
          model_noise_m_s: 0.003
          end_stop: 0.8
        objective: 0.7084925860374364
        ratio_to_passive: 0.7084925860374364
        exceedance: 0.002651666666666667
        exceedance_limit: 0.004
        evaluations: 15
        tuned_on:
          vehicles: fleet_train
          roads: validation
          seeds:
          - 500000
          - 500001
          - 500002
          - 500003
          - 500004
          - 500005
          - 500006
          - 500007
          - 500008
          - 500009
          - 500010
          - 500011
          - 500012
          - 500013
          - 500014
          - 500015
          - 500016
          - 500017
          - 500018
          - 500019
          - 500020
          - 500021
          - 500022
          - 500023
          - 500024
          - 500025
          - 500026
          - 500027
          - 500028
          - 500029
          sensor_noise: datasheet (ride_env_agents.evaluation.SENSORS)
          commands:
          - python scripts/fleet_classical_study.py tune --task AllDampers --family adaptive_lqg_iso --episodes
            30
      fleet_iso_lqr:
        params:
          rho: 0.0017782794100389228
          q_stroke:
          - 0.1
          - 0.05
          - 0.1
          - 0.0
          w_x: 2.0
          road_pole_hz: 0.1
          q_stroke_gain: 1.4
        objective: 0.6420847140533461
        ratio_to_passive: 0.6420847140533461
        exceedance: 0.0024783333333333333
        exceedance_limit: 0.004
        evaluations: 13
        tuned_on:
          vehicles: fleet_train
          roads: validation
          seeds:
          - 500000
          - 500001
          - 500002
          - 500003
          - 500004
          - 500005
          - 500006
          - 500007
          - 500008
          - 500009
          - 500010
          - 500011
          - 500012
          - 500013
          - 500014
          - 500015
          - 500016
          - 500017
          - 500018
          - 500019
          - 500020
          - 500021
          - 500022
          - 500023
          - 500024
          - 500025
          - 500026
          - 500027
          - 500028
          - 500029
          - 500030
          - 500031
          - 500032
          - 500033
          - 500034
          - 500035
          - 500036
          - 500037
          - 500038
          - 500039
          - 500040
          - 500041
          - 500042
          - 500043
          - 500044
          - 500045
          - 500046
          - 500047
          - 500048
          - 500049
          - 500050
          - 500051
          - 500052
          - 500053
          - 500054
          - 500055
          - 500056
          - 500057
          - 500058
          - 500059
          sensor_noise: none (full state)
          commands:
          - python scripts/fleet_classical_study.py tune --task AllDampers --family fleet_iso_lqr --episodes
            60
        validation_check:
          fleet: fleet_validation
          seeds:
          - 500060
          - 500061
          - 500062
          - 500063
          - 500064
          - 500065
          - 500066
          - 500067
          - 500068
          - 500069
          - 500070
          - 500071
          - 500072
          - 500073
          - 500074
          - 500075
          - 500076
          - 500077
          - 500078
          - 500079
          - 500080
          - 500081
          - 500082
          - 500083
          - 500084
          - 500085
          - 500086
          - 500087
          - 500088
          - 500089
          - 500090
          - 500091
          - 500092
          - 500093
          - 500094
          - 500095
          - 500096
          - 500097
          - 500098
          - 500099
          - 500100
          - 500101
          - 500102
          - 500103
          - 500104
          - 500105
          - 500106
          - 500107
          - 500108
          - 500109
          - 500110
          - 500111
          - 500112
          - 500113
          - 500114
          - 500115
          - 500116
          - 500117
          - 500118
          - 500119
          ratio_to_passive: 0.6375293749524482
          exceedance: 0.0028450000000000003
      fleet_lqg_iso:
        params:
          rho: 0.0017782794100389228
          q_stroke:
          - 0.1
          - 0.05
          - 0.1
          - 0.0
          w_x: 2.0
          road_pole_hz: 0.1
          q_stroke_gain: 0.1
          model_noise_m_s: 0.003
          usage_gain: 1500.0
          usage_power: 3.0
          rate_source: measured
          noise_floor: 0.02
          rate_pole_hz: 10.0
        objective: 0.664132004143714
        ratio_to_passive: 0.664132004143714
        exceedance: 0.003323333333333333
        exceedance_limit: 0.004
        evaluations: 15
        tuned_on:
          vehicles: fleet_train
          roads: validation
          seeds:
          - 500000
          - 500001
          - 500002
          - 500003
          - 500004
          - 500005
          - 500006
          - 500007
          - 500008
          - 500009
          - 500010
          - 500011
          - 500012
          - 500013
          - 500014
          - 500015
          - 500016
          - 500017
          - 500018
          - 500019
          - 500020
          - 500021
          - 500022
          - 500023
          - 500024
          - 500025
          - 500026
          - 500027
          - 500028
          - 500029
          - 500030
          - 500031
          - 500032
          - 500033
          - 500034
          - 500035
          - 500036
          - 500037
          - 500038
          - 500039
          - 500040
          - 500041
          - 500042
          - 500043
          - 500044
          - 500045
          - 500046
          - 500047
          - 500048
          - 500049
          - 500050
          - 500051
          - 500052
          - 500053
          - 500054
          - 500055
          - 500056
          - 500057
          - 500058
          - 500059
          sensor_noise: datasheet (ride_env_agents.evaluation.SENSORS)
          commands:
          - python scripts/fleet_classical_study.py tune --task AllDampers --family fleet_lqg_iso --episodes
            60
        validation_check:
          fleet: fleet_validation
          seeds:
          - 500060
          - 500061
          - 500062
          - 500063
          - 500064
          - 500065
          - 500066
          - 500067
          - 500068
          - 500069
          - 500070
          - 500071
          - 500072
          - 500073
          - 500074
          - 500075
          - 500076
          - 500077
          - 500078
          - 500079
          - 500080
          - 500081
          - 500082
          - 500083
          - 500084
          - 500085
          - 500086
          - 500087
          - 500088
          - 500089
          - 500090
          - 500091
          - 500092
          - 500093
          - 500094
          - 500095
          - 500096
          - 500097
          - 500098
          - 500099
          - 500100
          - 500101
          - 500102
          - 500103
          - 500104
          - 500105
          - 500106
          - 500107
          - 500108
          - 500109
          - 500110
          - 500111
          - 500112
          - 500113
          - 500114
          - 500115
          - 500116
          - 500117
          - 500118
          - 500119
          ratio_to_passive: 0.663005703825155
          exceedance: 0.0036866666666666667
    wall_clock_s: 1247.0
  SeatDamperPreview:
    target_metric: a_wz_m_s2
    episodes: 30
    episode_s: 20.0
    seeds:
    - 500000
    - 500001
    - 500002
    - 500003
    - 500004
    - 500005
    - 500006
    - 500007
    - 500008
    - 500009
    - 500010
    - 500011
    - 500012
    - 500013
    - 500014
    - 500015
    - 500016
    - 500017
    - 500018
    - 500019
    - 500020
    - 500021
    - 500022
    - 500023
    - 500024
    - 500025
    - 500026
    - 500027
    - 500028
    - 500029
    passive_target_mean: 0.37763501109324527
    controllers:
      preview_iso_lqr:
        params:
          rho: 0.056234132519034905
          q_stroke:
          - 0.1
          w_x: 1.0
          road_pole_hz: 0.02
        objective: 0.5651971638330765
        ratio_to_passive: 0.5651971638330765
        exceedance: 0.003931666666666667
        exceedance_limit: 0.004
        evaluations: 67
    wall_clock_s: 230.8
  AllDampersPreview:
    target_metric: a_v_m_s2
    episodes: 30
    episode_s: 20.0
    seeds:
    - 500000
    - 500001
    - 500002
    - 500003
    - 500004
    - 500005
    - 500006
    - 500007
    - 500008
    - 500009
    - 500010
    - 500011
    - 500012
    - 500013
    - 500014
    - 500015
    - 500016
    - 500017
    - 500018
    - 500019
    - 500020
    - 500021
    - 500022
    - 500023
    - 500024
    - 500025
    - 500026
    - 500027
    - 500028
    - 500029
    passive_target_mean: 0.5673694087935526
    controllers:
      preview_iso_lqr:
        params:
          rho: 0.1778279410038923
          q_stroke:
          - 0.2
          - 0.5
          - 0.3
          - 1.0
          w_x: 2.0
          road_pole_hz: 0.02
        objective: 0.6265433152934514
        ratio_to_passive: 0.6265433152934514
        exceedance: 0.0038633333333333336
        exceedance_limit: 0.004
        evaluations: 129
    wall_clock_s: 458.8
