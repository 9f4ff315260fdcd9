generated_by: ride-env tune --task SeatDamper --algo classical:clipped_iso_lqr --trials 60 --study iso_seat
  --no-progress
date: '2026-12-15'
method: Optuna TPE on validation roads (agents/tune.py); objective = mean target metric, recorded as the
  mean ratio to passive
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
    passive_target_mean: 0.3776350110926345
    controllers:
      clipped_iso_lqr:
        params:
          rho: 0.12380146833625276
          q_stroke:
          - 0.2100481778325951
          w_x: 1.0178162904280812
          road_pole_hz: 0.03673372598093982
        objective: 0.6082961806518328
        ratio_to_passive: 0.6082961806518328
        target_mean: 0.22944955280660576
        exceedance: 0.0037233333333333333
        exceedance_limit: 0.004
        evaluations: 60
        optuna_trial: 22
