# Written by scripts/build_ensemble.py; rebuild with
#   python scripts/build_ensemble.py --kind nominal --name nominal_r3_cv --n 32 --seed 2026 --scale 0.5 --acceptance cv
name: nominal_r3_cv
base: nominal
description: '32 plausible vehicles around nominal (round 3, the thesis reconstruction): drawn from the
  calibrated parameters'' documented ranges weighted by the calibration''s priors, each meeting every
  acceptance target of the cv set (the targets that hold unfitted in the cross-validation, the points
  within the tests'' tolerance plus the modal-truncation error, the physical checks; the others reported
  under targets) (scripts/build_ensemble.py; docs/RECONSTRUCTION.md, ''Ensembles'').'
seed: 2026
acceptance:
  drawn: 960
  accepted: 32
  rate: 0.033333
  passed_cheap_screen: 32
targets:
  required:
  - driver_a_wz
  - driver_a_wx
  - driver_a_v
  - trailer_a_wz
  - tires_driver_a_wx_pct
  - tires_driver_a_v_pct
  - trailer700_driver_a_v_pct
  - trailer_sweep_driver_a_v_pct
  - trailer_sweep_trailer_a_wz_pct
  - fw_rear_cab_best_vs_nominal_pct
  - t425_adjusted_driver_a_v_pct
  - tractor beaming below its input
  - one seat mode
  - gross weight over 80,000 and within 90,000 lb
  not_met_by_base:
  - body modes in 1.5-4 Hz
  - wheel hop in 10-12.5 Hz
  - trailer beaming 0-3 Hz above its input
  point_tolerance_m_s2:
    driver_a_wz: 0.018337
    driver_a_wx: 0.014826
    driver_a_v: 0.019036
    trailer_a_wz: 0.03231
  trend_intervals:
    tires_driver_a_wz_pct:
    - -1.0
    - 50.0
    tires_driver_a_wx_pct:
    - -9.0
    - -3.0
    tires_driver_a_v_pct:
    - -7.0
    - -2.0
    trailer700_driver_a_v_pct:
    - -2.0
    - 2.0
    trailer700_trailer_a_wz_pct:
    - -6.0
    - -1.0
    trailer_sweep_driver_a_v_pct:
    - 0.0
    - 2.0
    trailer_sweep_trailer_a_wz_pct:
    - 4.0
    - 14.0
    fw_full_cab_gap_pct:
    - 0.0
    - 0.0
    fw_rear_cab_stiff_end_gap_pct:
    - 0.0
    - 0.0
    fw_rear_cab_best_vs_nominal_pct:
    - -10.0
    - 0.0
    t425_unloaded_driver_a_v_pct:
    - -5.0
    - 5.0
    t425_adjusted_unloaded_driver_a_v_pct:
    - -35.0
    - -18.0
    t425_adjusted_driver_a_v_pct:
    - -35.0
    - -18.0
  acceptance: cv
  cv_source: docs/figures/reconstruction/cv_round3.json
  held_unfitted:
  - driver_a_v
  - trailer_a_wz
  - tires_driver_a_wx_pct
  - tires_driver_a_v_pct
  - trailer700_driver_a_v_pct
  - trailer_sweep_driver_a_v_pct
  - trailer_sweep_trailer_a_wz_pct
  - fw_rear_cab_best_vs_nominal_pct
  - t425_adjusted_driver_a_v_pct
  only_when_fitted:
  - driver_a_wz
  - driver_a_wx
  - tires_driver_a_wz_pct
  - trailer700_trailer_a_wz_pct
  - fw_full_cab_gap_pct
  - fw_rear_cab_stiff_end_gap_pct
  - t425_unloaded_driver_a_v_pct
  - t425_adjusted_unloaded_driver_a_v_pct
  model_error_m_s2:
    driver_a_wz: 0.008337
    driver_a_wx: 0.004826
    driver_a_v: 0.009036
    trailer_a_wz: 0.00231
  model_error_source: 'docs/figures/reconstruction/frame_modes.json: |nominal with the most frame bending
    modes studied - with one| (modal truncation); added to the tests'' tolerance'
  reported_not_required:
    tires_driver_a_wz_pct:
      members_meeting_it: 0
      allowed:
      - -1.0
      - 50.0
      min: -7.717194
      median: -4.276933
      max: -1.989981
    trailer700_trailer_a_wz_pct:
      members_meeting_it: 8
      allowed:
      - -6.0
      - -1.0
      min: -7.699845
      median: -6.36752
      max: -5.78903
    fw_full_cab_gap_pct:
      members_meeting_it: 2
      allowed:
      - 0.0
      - 0.0
      min: 0.0
      median: 0.438323
      max: 3.395958
    fw_rear_cab_stiff_end_gap_pct:
      members_meeting_it: 32
      allowed:
      - 0.0
      - 0.0
      min: 0.0
      median: 0.0
      max: 0.0
    t425_unloaded_driver_a_v_pct:
      members_meeting_it: 28
      allowed:
      - -5.0
      - 5.0
      min: 2.367809
      median: 3.827169
      max: 6.223428
    t425_adjusted_unloaded_driver_a_v_pct:
      members_meeting_it: 13
      allowed:
      - -35.0
      - -18.0
      min: -25.787809
      median: -16.160163
      max: -9.125046
    fw_full_cab_minimum_interior:
      members_meeting_it: 11
      min: 0.0
      median: 0.0
      max: 1.0
    driver_a_wz within the tests' ±0.01 m/s²:
      members_meeting_it: 17
    driver_a_wx within the tests' ±0.01 m/s²:
      members_meeting_it: 24
    driver_a_v within the tests' ±0.01 m/s²:
      members_meeting_it: 12
    trailer_a_wz within the tests' ±0.03 m/s²:
      members_meeting_it: 31
proposal:
  kind: Laplace approximation of the calibration posterior at the base (prior weight per unit of normalised
    range 2.0), reflected into the ranges
  scale: 0.5
  keys:
  - mass.seat_kg
  - geometry.h1_m
  - geometry.b_seat_m
  - geometry.b_e_m
  - geometry.b_a1_m
  - geometry.trailer_cg_loaded_m
  - cab_mounts.rear_k_N_per_m
  - mass.trailer_loaded_kg
  - suspension.axle4_c_N_s_per_m
  - mass.trailer_loaded_pitch_inertia_kg_m2
  - geometry.b_fw_m
  - mass.tractor_frame_pitch_inertia_kg_m2
  - mass.axle2_kg
  - cab_mounts.full_front_k_N_per_m
  - cab_mounts.full_rear_k_N_per_m
  - cab_mounts.full_rear_c_N_s_per_m
  - cab_mounts.full_front_c_N_s_per_m
  - geometry.b_a4_m
  - mass.axle1_kg
  sd_fraction_of_range:
    mass.seat_kg: 0.229153
    geometry.h1_m: 0.06397
    geometry.b_seat_m: 0.183046
    geometry.b_e_m: 0.15771
    geometry.b_a1_m: 0.199136
    geometry.trailer_cg_loaded_m: 0.134904
    cab_mounts.rear_k_N_per_m: 0.09463
    mass.trailer_loaded_kg: 0.010006
    suspension.axle4_c_N_s_per_m: 0.20491
    mass.trailer_loaded_pitch_inertia_kg_m2: 0.121586
    geometry.b_fw_m: 0.162995
    mass.tractor_frame_pitch_inertia_kg_m2: 0.173603
    mass.axle2_kg: 0.128716
    cab_mounts.full_front_k_N_per_m: 0.242385
    cab_mounts.full_rear_k_N_per_m: 0.082916
    cab_mounts.full_rear_c_N_s_per_m: 0.070259
    cab_mounts.full_front_c_N_s_per_m: 0.246439
    geometry.b_a4_m: 0.19956
    mass.axle1_kg: 0.21576
spread:
  mass.seat_kg:
    min: 126.49519168782419
    median: 139.88916669987648
    max: 144.93279640674308
    range:
    - 100.0
    - 145.0
    base: 144.999244
  geometry.h1_m:
    min: 0.8353287041300634
    median: 0.8655359693499902
    max: 0.9102617266552688
    range:
    - 0.3
    - 1.0
    base: 0.865681
  geometry.b_seat_m:
    min: 1.4068656294579411
    median: 1.465701894335251
    max: 1.4996216115414014
    range:
    - 0.8
    - 1.5
    base: 1.5
  geometry.b_e_m:
    min: 1.324017908436118
    median: 1.4128579971959192
    max: 1.5124238994218422
    range:
    - 1.3
    - 2.3
    base: 1.306854
  geometry.b_a1_m:
    min: 1.1001268712646237
    median: 1.1333413781010373
    max: 1.2078545942771615
    range:
    - 1.1
    - 1.6
    base: 1.100296
  geometry.trailer_cg_loaded_m:
    min: 6.001799585774136
    median: 6.069996401023937
    max: 6.180278662361921
    range:
    - 6.0
    - 7.6
    base: 6.000242
  cab_mounts.rear_k_N_per_m:
    min: 72969.09501136377
    median: 106650.31823869018
    max: 147528.85028238856
    range:
    - 30000.0
    - 400000.0
    base: 109927.307077
  mass.trailer_loaded_kg:
    min: 25451.181171120526
    median: 25650.04970816282
    max: 25807.942716032532
    range:
    - 22000.0
    - 29000.0
    base: 25674.641237
  suspension.axle4_c_N_s_per_m:
    min: 30910.160964544677
    median: 38063.064934027934
    max: 39939.42052522866
    range:
    - 10000.0
    - 40000.0
    base: 39800.006401
  mass.trailer_loaded_pitch_inertia_kg_m2:
    min: 480527.3803606281
    median: 556369.7184588899
    max: 612877.2488657939
    range:
    - 350000.0
    - 800000.0
    base: 542043.395915
  geometry.b_fw_m:
    min: 5.434164836465136
    median: 5.5431205553848075
    max: 5.6303432259170405
    range:
    - 5.2
    - 5.7
    base: 5.517657
  mass.tractor_frame_pitch_inertia_kg_m2:
    min: 9632.598485140345
    median: 13094.446397869962
    max: 17494.79972263447
    range:
    - 8000.0
    - 30000.0
    base: 16862.608509
  mass.axle2_kg:
    min: 853.637074314435
    median: 975.0786985027785
    max: 1103.2672298897473
    range:
    - 700.0
    - 1200.0
    base: 957.704211
  cab_mounts.full_front_k_N_per_m:
    min: 104491.79057944127
    median: 324983.0936925261
    max: 475848.87210568227
    range:
    - 100000.0
    - 600000.0
    base: 355996.56492
  cab_mounts.full_rear_k_N_per_m:
    min: 47899.93564603424
    median: 102585.88884537132
    max: 152806.35857340423
    range:
    - 30000.0
    - 400000.0
    base: 96533.962985
  cab_mounts.full_rear_c_N_s_per_m:
    min: 2725.965736446014
    median: 4904.60239752549
    max: 6417.343231233047
    range:
    - 2000.0
    - 20000.0
    base: 5721.708216
  cab_mounts.full_front_c_N_s_per_m:
    min: 3023.7027330369724
    median: 7946.416506926513
    max: 17135.551726772417
    range:
    - 2000.0
    - 20000.0
    base: 6482.264677
  geometry.b_a4_m:
    min: 11.87307843550569
    median: 12.350198323232483
    max: 12.498657523652058
    range:
    - 10.5
    - 12.5
    base: 12.499264
  mass.axle1_kg:
    min: 455.08578590275846
    median: 573.2296266821888
    max: 700.7835990188572
    range:
    - 450.0
    - 800.0
    base: 581.407422
  geometry.b_a5_m:
    min: 13.09307843550569
    median: 13.570198323232482
    max: 13.718657523652059
    range: null
    base: 13.719264
  suspension.axle5_c_N_s_per_m:
    min: 30910.160964544677
    median: 38063.064934027934
    max: 39939.42052522866
    range: null
    base: 39800.006401
  mass.axle3_kg:
    min: 853.637074314435
    median: 975.0786985027785
    max: 1103.2672298897473
    range: null
    base: 957.704211
members:
- mass.seat_kg: 138.222447
  geometry.h1_m: 0.843104
  geometry.b_seat_m: 1.485774
  geometry.b_e_m: 1.390687
  geometry.b_a1_m: 1.207855
  geometry.trailer_cg_loaded_m: 6.066128
  cab_mounts.rear_k_N_per_m: 85517.428229
  mass.trailer_loaded_kg: 25515.600756
  suspension.axle4_c_N_s_per_m: 39373.121788
  mass.trailer_loaded_pitch_inertia_kg_m2: 588512.715412
  geometry.b_fw_m: 5.46901
  mass.tractor_frame_pitch_inertia_kg_m2: 14494.964426
  mass.axle2_kg: 1077.374238
  cab_mounts.full_front_k_N_per_m: 369074.119157
  cab_mounts.full_rear_k_N_per_m: 104916.603922
  cab_mounts.full_rear_c_N_s_per_m: 5307.814112
  cab_mounts.full_front_c_N_s_per_m: 11270.748354
  geometry.b_a4_m: 12.378997
  mass.axle1_kg: 510.787799
  geometry.b_a5_m: 13.598997
  suspension.axle5_c_N_s_per_m: 39373.121788
  mass.axle3_kg: 1077.374238
- mass.seat_kg: 130.699349
  geometry.h1_m: 0.835329
  geometry.b_seat_m: 1.438651
  geometry.b_e_m: 1.480604
  geometry.b_a1_m: 1.110453
  geometry.trailer_cg_loaded_m: 6.010868
  cab_mounts.rear_k_N_per_m: 72969.095011
  mass.trailer_loaded_kg: 25657.949813
  suspension.axle4_c_N_s_per_m: 37518.747465
  mass.trailer_loaded_pitch_inertia_kg_m2: 480527.380361
  geometry.b_fw_m: 5.516029
  mass.tractor_frame_pitch_inertia_kg_m2: 13352.35262
  mass.axle2_kg: 982.578484
  cab_mounts.full_front_k_N_per_m: 458681.004683
  cab_mounts.full_rear_k_N_per_m: 87581.760808
  cab_mounts.full_rear_c_N_s_per_m: 5381.233497
  cab_mounts.full_front_c_N_s_per_m: 8330.932928
  geometry.b_a4_m: 11.873078
  mass.axle1_kg: 561.912835
  geometry.b_a5_m: 13.093078
  suspension.axle5_c_N_s_per_m: 37518.747465
  mass.axle3_kg: 982.578484
- mass.seat_kg: 138.624281
  geometry.h1_m: 0.874222
  geometry.b_seat_m: 1.489182
  geometry.b_e_m: 1.433849
  geometry.b_a1_m: 1.134047
  geometry.trailer_cg_loaded_m: 6.151425
  cab_mounts.rear_k_N_per_m: 116004.875758
  mass.trailer_loaded_kg: 25612.350687
  suspension.axle4_c_N_s_per_m: 39277.620453
  mass.trailer_loaded_pitch_inertia_kg_m2: 610540.784902
  geometry.b_fw_m: 5.569937
  mass.tractor_frame_pitch_inertia_kg_m2: 12965.008589
  mass.axle2_kg: 1006.280338
  cab_mounts.full_front_k_N_per_m: 443471.264421
  cab_mounts.full_rear_k_N_per_m: 47899.935646
  cab_mounts.full_rear_c_N_s_per_m: 4900.304985
  cab_mounts.full_front_c_N_s_per_m: 7532.148523
  geometry.b_a4_m: 12.498658
  mass.axle1_kg: 550.426066
  geometry.b_a5_m: 13.718658
  suspension.axle5_c_N_s_per_m: 39277.620453
  mass.axle3_kg: 1006.280338
- mass.seat_kg: 141.14541
  geometry.h1_m: 0.870538
  geometry.b_seat_m: 1.469106
  geometry.b_e_m: 1.373867
  geometry.b_a1_m: 1.154804
  geometry.trailer_cg_loaded_m: 6.067023
  cab_mounts.rear_k_N_per_m: 116290.092587
  mass.trailer_loaded_kg: 25671.432155
  suspension.axle4_c_N_s_per_m: 38821.159466
  mass.trailer_loaded_pitch_inertia_kg_m2: 534216.565058
  geometry.b_fw_m: 5.54262
  mass.tractor_frame_pitch_inertia_kg_m2: 13969.782199
  mass.axle2_kg: 978.05065
  cab_mounts.full_front_k_N_per_m: 178031.000048
  cab_mounts.full_rear_k_N_per_m: 134219.671055
  cab_mounts.full_rear_c_N_s_per_m: 4908.89981
  cab_mounts.full_front_c_N_s_per_m: 6043.901749
  geometry.b_a4_m: 12.17471
  mass.axle1_kg: 524.365853
  geometry.b_a5_m: 13.39471
  suspension.axle5_c_N_s_per_m: 38821.159466
  mass.axle3_kg: 978.05065
- mass.seat_kg: 142.866884
  geometry.h1_m: 0.864682
  geometry.b_seat_m: 1.495079
  geometry.b_e_m: 1.348199
  geometry.b_a1_m: 1.111253
  geometry.trailer_cg_loaded_m: 6.051717
  cab_mounts.rear_k_N_per_m: 117641.997349
  mass.trailer_loaded_kg: 25619.532357
  suspension.axle4_c_N_s_per_m: 38003.308164
  mass.trailer_loaded_pitch_inertia_kg_m2: 577403.127934
  geometry.b_fw_m: 5.559375
  mass.tractor_frame_pitch_inertia_kg_m2: 14103.076031
  mass.axle2_kg: 915.348642
  cab_mounts.full_front_k_N_per_m: 340658.488802
  cab_mounts.full_rear_k_N_per_m: 80413.283172
  cab_mounts.full_rear_c_N_s_per_m: 4927.640401
  cab_mounts.full_front_c_N_s_per_m: 3826.890472
  geometry.b_a4_m: 12.249991
  mass.axle1_kg: 700.363051
  geometry.b_a5_m: 13.469991
  suspension.axle5_c_N_s_per_m: 38003.308164
  mass.axle3_kg: 915.348642
- mass.seat_kg: 140.736329
  geometry.h1_m: 0.898052
  geometry.b_seat_m: 1.416605
  geometry.b_e_m: 1.366475
  geometry.b_a1_m: 1.165594
  geometry.trailer_cg_loaded_m: 6.0496
  cab_mounts.rear_k_N_per_m: 124076.81903
  mass.trailer_loaded_kg: 25451.181171
  suspension.axle4_c_N_s_per_m: 36518.303593
  mass.trailer_loaded_pitch_inertia_kg_m2: 593303.108025
  geometry.b_fw_m: 5.484473
  mass.tractor_frame_pitch_inertia_kg_m2: 14992.758148
  mass.axle2_kg: 1103.26723
  cab_mounts.full_front_k_N_per_m: 348329.347824
  cab_mounts.full_rear_k_N_per_m: 73839.485262
  cab_mounts.full_rear_c_N_s_per_m: 4966.400891
  cab_mounts.full_front_c_N_s_per_m: 3568.440514
  geometry.b_a4_m: 12.386095
  mass.axle1_kg: 455.085786
  geometry.b_a5_m: 13.606095
  suspension.axle5_c_N_s_per_m: 36518.303593
  mass.axle3_kg: 1103.26723
- mass.seat_kg: 142.970084
  geometry.h1_m: 0.881716
  geometry.b_seat_m: 1.494884
  geometry.b_e_m: 1.447542
  geometry.b_a1_m: 1.121171
  geometry.trailer_cg_loaded_m: 6.180279
  cab_mounts.rear_k_N_per_m: 123961.498971
  mass.trailer_loaded_kg: 25741.032882
  suspension.axle4_c_N_s_per_m: 38677.676746
  mass.trailer_loaded_pitch_inertia_kg_m2: 555225.327402
  geometry.b_fw_m: 5.615295
  mass.tractor_frame_pitch_inertia_kg_m2: 11256.218643
  mass.axle2_kg: 892.454556
  cab_mounts.full_front_k_N_per_m: 374747.386034
  cab_mounts.full_rear_k_N_per_m: 88952.627527
  cab_mounts.full_rear_c_N_s_per_m: 4335.540882
  cab_mounts.full_front_c_N_s_per_m: 5774.653885
  geometry.b_a4_m: 12.071953
  mass.axle1_kg: 675.981634
  geometry.b_a5_m: 13.291953
  suspension.axle5_c_N_s_per_m: 38677.676746
  mass.axle3_kg: 892.454556
- mass.seat_kg: 139.447856
  geometry.h1_m: 0.841495
  geometry.b_seat_m: 1.468556
  geometry.b_e_m: 1.439129
  geometry.b_a1_m: 1.188103
  geometry.trailer_cg_loaded_m: 6.106062
  cab_mounts.rear_k_N_per_m: 88915.90475
  mass.trailer_loaded_kg: 25707.134537
  suspension.axle4_c_N_s_per_m: 38900.670905
  mass.trailer_loaded_pitch_inertia_kg_m2: 575877.368708
  geometry.b_fw_m: 5.481007
  mass.tractor_frame_pitch_inertia_kg_m2: 13524.997112
  mass.axle2_kg: 928.055538
  cab_mounts.full_front_k_N_per_m: 379556.095456
  cab_mounts.full_rear_k_N_per_m: 133816.179408
  cab_mounts.full_rear_c_N_s_per_m: 5211.995603
  cab_mounts.full_front_c_N_s_per_m: 17135.551727
  geometry.b_a4_m: 12.344092
  mass.axle1_kg: 628.668098
  geometry.b_a5_m: 13.564092
  suspension.axle5_c_N_s_per_m: 38900.670905
  mass.axle3_kg: 928.055538
- mass.seat_kg: 143.161879
  geometry.h1_m: 0.865312
  geometry.b_seat_m: 1.479944
  geometry.b_e_m: 1.375282
  geometry.b_a1_m: 1.100392
  geometry.trailer_cg_loaded_m: 6.091122
  cab_mounts.rear_k_N_per_m: 105655.874934
  mass.trailer_loaded_kg: 25700.600767
  suspension.axle4_c_N_s_per_m: 39340.123251
  mass.trailer_loaded_pitch_inertia_kg_m2: 581337.248988
  geometry.b_fw_m: 5.507783
  mass.tractor_frame_pitch_inertia_kg_m2: 16193.839666
  mass.axle2_kg: 931.946922
  cab_mounts.full_front_k_N_per_m: 433768.433318
  cab_mounts.full_rear_k_N_per_m: 81007.776515
  cab_mounts.full_rear_c_N_s_per_m: 5663.2893
  cab_mounts.full_front_c_N_s_per_m: 6846.233919
  geometry.b_a4_m: 12.338145
  mass.axle1_kg: 641.004466
  geometry.b_a5_m: 13.558145
  suspension.axle5_c_N_s_per_m: 39340.123251
  mass.axle3_kg: 931.946922
- mass.seat_kg: 126.68975
  geometry.h1_m: 0.836647
  geometry.b_seat_m: 1.496648
  geometry.b_e_m: 1.506905
  geometry.b_a1_m: 1.119489
  geometry.trailer_cg_loaded_m: 6.106646
  cab_mounts.rear_k_N_per_m: 82076.968638
  mass.trailer_loaded_kg: 25711.615251
  suspension.axle4_c_N_s_per_m: 34812.859403
  mass.trailer_loaded_pitch_inertia_kg_m2: 545239.339722
  geometry.b_fw_m: 5.553704
  mass.tractor_frame_pitch_inertia_kg_m2: 12954.270732
  mass.axle2_kg: 934.772483
  cab_mounts.full_front_k_N_per_m: 122585.534823
  cab_mounts.full_rear_k_N_per_m: 145708.491945
  cab_mounts.full_rear_c_N_s_per_m: 4828.694666
  cab_mounts.full_front_c_N_s_per_m: 8938.760706
  geometry.b_a4_m: 12.120933
  mass.axle1_kg: 625.487395
  geometry.b_a5_m: 13.340933
  suspension.axle5_c_N_s_per_m: 34812.859403
  mass.axle3_kg: 934.772483
- mass.seat_kg: 143.384967
  geometry.h1_m: 0.895424
  geometry.b_seat_m: 1.406866
  geometry.b_e_m: 1.407479
  geometry.b_a1_m: 1.127989
  geometry.trailer_cg_loaded_m: 6.049863
  cab_mounts.rear_k_N_per_m: 122509.365498
  mass.trailer_loaded_kg: 25635.57964
  suspension.axle4_c_N_s_per_m: 36212.659389
  mass.trailer_loaded_pitch_inertia_kg_m2: 571258.820477
  geometry.b_fw_m: 5.511596
  mass.tractor_frame_pitch_inertia_kg_m2: 14203.82764
  mass.axle2_kg: 1024.240894
  cab_mounts.full_front_k_N_per_m: 302244.24841
  cab_mounts.full_rear_k_N_per_m: 83441.039675
  cab_mounts.full_rear_c_N_s_per_m: 4741.706585
  cab_mounts.full_front_c_N_s_per_m: 3023.702733
  geometry.b_a4_m: 12.393462
  mass.axle1_kg: 529.011696
  geometry.b_a5_m: 13.613462
  suspension.axle5_c_N_s_per_m: 36212.659389
  mass.axle3_kg: 1024.240894
- mass.seat_kg: 140.937644
  geometry.h1_m: 0.910262
  geometry.b_seat_m: 1.451919
  geometry.b_e_m: 1.49587
  geometry.b_a1_m: 1.101799
  geometry.trailer_cg_loaded_m: 6.084724
  cab_mounts.rear_k_N_per_m: 147528.850282
  mass.trailer_loaded_kg: 25664.950469
  suspension.axle4_c_N_s_per_m: 34487.040673
  mass.trailer_loaded_pitch_inertia_kg_m2: 612251.571478
  geometry.b_fw_m: 5.630343
  mass.tractor_frame_pitch_inertia_kg_m2: 9632.598485
  mass.axle2_kg: 929.755863
  cab_mounts.full_front_k_N_per_m: 279909.903238
  cab_mounts.full_rear_k_N_per_m: 109516.316444
  cab_mounts.full_rear_c_N_s_per_m: 2725.965736
  cab_mounts.full_front_c_N_s_per_m: 13416.09548
  geometry.b_a4_m: 12.376367
  mass.axle1_kg: 677.693195
  geometry.b_a5_m: 13.596367
  suspension.axle5_c_N_s_per_m: 34487.040673
  mass.axle3_kg: 929.755863
- mass.seat_kg: 133.512918
  geometry.h1_m: 0.851733
  geometry.b_seat_m: 1.460131
  geometry.b_e_m: 1.507932
  geometry.b_a1_m: 1.128632
  geometry.trailer_cg_loaded_m: 6.022446
  cab_mounts.rear_k_N_per_m: 88807.923529
  mass.trailer_loaded_kg: 25735.976436
  suspension.axle4_c_N_s_per_m: 39246.258711
  mass.trailer_loaded_pitch_inertia_kg_m2: 546072.020931
  geometry.b_fw_m: 5.502839
  mass.tractor_frame_pitch_inertia_kg_m2: 13025.43956
  mass.axle2_kg: 967.621194
  cab_mounts.full_front_k_N_per_m: 475848.872106
  cab_mounts.full_rear_k_N_per_m: 97721.187917
  cab_mounts.full_rear_c_N_s_per_m: 4913.608888
  cab_mounts.full_front_c_N_s_per_m: 13675.46475
  geometry.b_a4_m: 12.433865
  mass.axle1_kg: 540.734579
  geometry.b_a5_m: 13.653865
  suspension.axle5_c_N_s_per_m: 39246.258711
  mass.axle3_kg: 967.621194
- mass.seat_kg: 136.51007
  geometry.h1_m: 0.869806
  geometry.b_seat_m: 1.486462
  geometry.b_e_m: 1.406673
  geometry.b_a1_m: 1.153319
  geometry.trailer_cg_loaded_m: 6.014465
  cab_mounts.rear_k_N_per_m: 107644.761543
  mass.trailer_loaded_kg: 25632.915048
  suspension.axle4_c_N_s_per_m: 38122.821704
  mass.trailer_loaded_pitch_inertia_kg_m2: 546641.102535
  geometry.b_fw_m: 5.543621
  mass.tractor_frame_pitch_inertia_kg_m2: 12872.024087
  mass.axle2_kg: 1077.455476
  cab_mounts.full_front_k_N_per_m: 104491.790579
  cab_mounts.full_rear_k_N_per_m: 152806.358573
  cab_mounts.full_rear_c_N_s_per_m: 4213.033468
  cab_mounts.full_front_c_N_s_per_m: 11258.624961
  geometry.b_a4_m: 12.45545
  mass.axle1_kg: 498.159946
  geometry.b_a5_m: 13.67545
  suspension.axle5_c_N_s_per_m: 38122.821704
  mass.axle3_kg: 1077.455476
- mass.seat_kg: 139.407361
  geometry.h1_m: 0.8514
  geometry.b_seat_m: 1.462355
  geometry.b_e_m: 1.492573
  geometry.b_a1_m: 1.163132
  geometry.trailer_cg_loaded_m: 6.133
  cab_mounts.rear_k_N_per_m: 92619.846248
  mass.trailer_loaded_kg: 25632.590824
  suspension.axle4_c_N_s_per_m: 36808.059793
  mass.trailer_loaded_pitch_inertia_kg_m2: 530836.262712
  geometry.b_fw_m: 5.530447
  mass.tractor_frame_pitch_inertia_kg_m2: 11751.33882
  mass.axle2_kg: 929.802822
  cab_mounts.full_front_k_N_per_m: 320893.445962
  cab_mounts.full_rear_k_N_per_m: 100255.173769
  cab_mounts.full_rear_c_N_s_per_m: 4996.474979
  cab_mounts.full_front_c_N_s_per_m: 4223.847445
  geometry.b_a4_m: 12.022325
  mass.axle1_kg: 649.987609
  geometry.b_a5_m: 13.242325
  suspension.axle5_c_N_s_per_m: 36808.059793
  mass.axle3_kg: 929.802822
- mass.seat_kg: 134.920577
  geometry.h1_m: 0.866996
  geometry.b_seat_m: 1.476388
  geometry.b_e_m: 1.37639
  geometry.b_a1_m: 1.144084
  geometry.trailer_cg_loaded_m: 6.010496
  cab_mounts.rear_k_N_per_m: 116102.600842
  mass.trailer_loaded_kg: 25617.605154
  suspension.axle4_c_N_s_per_m: 36022.516918
  mass.trailer_loaded_pitch_inertia_kg_m2: 567471.27851
  geometry.b_fw_m: 5.582681
  mass.tractor_frame_pitch_inertia_kg_m2: 12038.771134
  mass.axle2_kg: 1056.441688
  cab_mounts.full_front_k_N_per_m: 325815.607101
  cab_mounts.full_rear_k_N_per_m: 108460.797605
  cab_mounts.full_rear_c_N_s_per_m: 3673.887743
  cab_mounts.full_front_c_N_s_per_m: 14300.163951
  geometry.b_a4_m: 12.356305
  mass.axle1_kg: 500.728198
  geometry.b_a5_m: 13.576305
  suspension.axle5_c_N_s_per_m: 36022.516918
  mass.axle3_kg: 1056.441688
- mass.seat_kg: 136.200506
  geometry.h1_m: 0.852648
  geometry.b_seat_m: 1.441276
  geometry.b_e_m: 1.512424
  geometry.b_a1_m: 1.185752
  geometry.trailer_cg_loaded_m: 6.06326
  cab_mounts.rear_k_N_per_m: 84298.121362
  mass.trailer_loaded_kg: 25652.501607
  suspension.axle4_c_N_s_per_m: 37569.297019
  mass.trailer_loaded_pitch_inertia_kg_m2: 519283.806128
  geometry.b_fw_m: 5.483191
  mass.tractor_frame_pitch_inertia_kg_m2: 11776.953338
  mass.axle2_kg: 1006.082133
  cab_mounts.full_front_k_N_per_m: 356671.949401
  cab_mounts.full_rear_k_N_per_m: 75878.272525
  cab_mounts.full_rear_c_N_s_per_m: 5265.759609
  cab_mounts.full_front_c_N_s_per_m: 3869.181024
  geometry.b_a4_m: 12.184102
  mass.axle1_kg: 525.23177
  geometry.b_a5_m: 13.404102
  suspension.axle5_c_N_s_per_m: 37569.297019
  mass.axle3_kg: 1006.082133
- mass.seat_kg: 143.928778
  geometry.h1_m: 0.899286
  geometry.b_seat_m: 1.465878
  geometry.b_e_m: 1.417161
  geometry.b_a1_m: 1.125883
  geometry.trailer_cg_loaded_m: 6.099855
  cab_mounts.rear_k_N_per_m: 137492.392855
  mass.trailer_loaded_kg: 25648.305689
  suspension.axle4_c_N_s_per_m: 30910.160965
  mass.trailer_loaded_pitch_inertia_kg_m2: 612877.248866
  geometry.b_fw_m: 5.564704
  mass.tractor_frame_pitch_inertia_kg_m2: 12502.639446
  mass.axle2_kg: 955.962834
  cab_mounts.full_front_k_N_per_m: 268792.610437
  cab_mounts.full_rear_k_N_per_m: 116940.460442
  cab_mounts.full_rear_c_N_s_per_m: 3912.94658
  cab_mounts.full_front_c_N_s_per_m: 12170.28419
  geometry.b_a4_m: 12.224941
  mass.axle1_kg: 627.083868
  geometry.b_a5_m: 13.444941
  suspension.axle5_c_N_s_per_m: 30910.160965
  mass.axle3_kg: 955.962834
- mass.seat_kg: 135.546917
  geometry.h1_m: 0.860583
  geometry.b_seat_m: 1.45449
  geometry.b_e_m: 1.408555
  geometry.b_a1_m: 1.131791
  geometry.trailer_cg_loaded_m: 6.060453
  cab_mounts.rear_k_N_per_m: 97811.332131
  mass.trailer_loaded_kg: 25586.966751
  suspension.axle4_c_N_s_per_m: 38148.993192
  mass.trailer_loaded_pitch_inertia_kg_m2: 519607.25619
  geometry.b_fw_m: 5.524033
  mass.tractor_frame_pitch_inertia_kg_m2: 13650.667713
  mass.axle2_kg: 1067.790533
  cab_mounts.full_front_k_N_per_m: 324150.580284
  cab_mounts.full_rear_k_N_per_m: 67317.219571
  cab_mounts.full_rear_c_N_s_per_m: 5115.281269
  cab_mounts.full_front_c_N_s_per_m: 4890.122911
  geometry.b_a4_m: 12.248404
  mass.axle1_kg: 456.520317
  geometry.b_a5_m: 13.468404
  suspension.axle5_c_N_s_per_m: 38148.993192
  mass.axle3_kg: 1067.790533
- mass.seat_kg: 135.639477
  geometry.h1_m: 0.844203
  geometry.b_seat_m: 1.452494
  geometry.b_e_m: 1.447235
  geometry.b_a1_m: 1.158379
  geometry.trailer_cg_loaded_m: 6.127791
  cab_mounts.rear_k_N_per_m: 96138.792274
  mass.trailer_loaded_kg: 25698.213771
  suspension.axle4_c_N_s_per_m: 39266.729938
  mass.trailer_loaded_pitch_inertia_kg_m2: 555042.644116
  geometry.b_fw_m: 5.574304
  mass.tractor_frame_pitch_inertia_kg_m2: 11993.438486
  mass.axle2_kg: 945.169294
  cab_mounts.full_front_k_N_per_m: 218272.620843
  cab_mounts.full_rear_k_N_per_m: 106013.401918
  cab_mounts.full_rear_c_N_s_per_m: 5067.425446
  cab_mounts.full_front_c_N_s_per_m: 3170.663732
  geometry.b_a4_m: 12.251634
  mass.axle1_kg: 572.758584
  geometry.b_a5_m: 13.471634
  suspension.axle5_c_N_s_per_m: 39266.729938
  mass.axle3_kg: 945.169294
- mass.seat_kg: 134.972906
  geometry.h1_m: 0.844764
  geometry.b_seat_m: 1.465525
  geometry.b_e_m: 1.439492
  geometry.b_a1_m: 1.102404
  geometry.trailer_cg_loaded_m: 6.049013
  cab_mounts.rear_k_N_per_m: 97258.307495
  mass.trailer_loaded_kg: 25781.405119
  suspension.axle4_c_N_s_per_m: 38845.230308
  mass.trailer_loaded_pitch_inertia_kg_m2: 549806.56351
  geometry.b_fw_m: 5.558402
  mass.tractor_frame_pitch_inertia_kg_m2: 13108.755009
  mass.axle2_kg: 853.637074
  cab_mounts.full_front_k_N_per_m: 177814.8561
  cab_mounts.full_rear_k_N_per_m: 147018.038398
  cab_mounts.full_rear_c_N_s_per_m: 4880.738428
  cab_mounts.full_front_c_N_s_per_m: 10698.823193
  geometry.b_a4_m: 12.451622
  mass.axle1_kg: 700.783599
  geometry.b_a5_m: 13.671622
  suspension.axle5_c_N_s_per_m: 38845.230308
  mass.axle3_kg: 853.637074
- mass.seat_kg: 144.211166
  geometry.h1_m: 0.847888
  geometry.b_seat_m: 1.485514
  geometry.b_e_m: 1.329405
  geometry.b_a1_m: 1.170495
  geometry.trailer_cg_loaded_m: 6.021112
  cab_mounts.rear_k_N_per_m: 87786.940662
  mass.trailer_loaded_kg: 25628.208714
  suspension.axle4_c_N_s_per_m: 38686.026663
  mass.trailer_loaded_pitch_inertia_kg_m2: 538768.012041
  geometry.b_fw_m: 5.434165
  mass.tractor_frame_pitch_inertia_kg_m2: 17494.799723
  mass.axle2_kg: 1021.146754
  cab_mounts.full_front_k_N_per_m: 216744.914334
  cab_mounts.full_rear_k_N_per_m: 128726.057855
  cab_mounts.full_rear_c_N_s_per_m: 6417.343231
  cab_mounts.full_front_c_N_s_per_m: 4958.179584
  geometry.b_a4_m: 12.45992
  mass.axle1_kg: 460.898506
  geometry.b_a5_m: 13.67992
  suspension.axle5_c_N_s_per_m: 38686.026663
  mass.axle3_kg: 1021.146754
- mass.seat_kg: 144.932796
  geometry.h1_m: 0.878909
  geometry.b_seat_m: 1.498117
  geometry.b_e_m: 1.338965
  geometry.b_a1_m: 1.152772
  geometry.trailer_cg_loaded_m: 6.09178
  cab_mounts.rear_k_N_per_m: 125286.159474
  mass.trailer_loaded_kg: 25571.789222
  suspension.axle4_c_N_s_per_m: 34285.14994
  mass.trailer_loaded_pitch_inertia_kg_m2: 557514.109516
  geometry.b_fw_m: 5.564614
  mass.tractor_frame_pitch_inertia_kg_m2: 12736.022943
  mass.axle2_kg: 985.64859
  cab_mounts.full_front_k_N_per_m: 331195.542916
  cab_mounts.full_rear_k_N_per_m: 63571.052721
  cab_mounts.full_rear_c_N_s_per_m: 4658.10315
  cab_mounts.full_front_c_N_s_per_m: 4692.944856
  geometry.b_a4_m: 12.483597
  mass.axle1_kg: 609.489561
  geometry.b_a5_m: 13.703597
  suspension.axle5_c_N_s_per_m: 34285.14994
  mass.axle3_kg: 985.64859
- mass.seat_kg: 143.020851
  geometry.h1_m: 0.86576
  geometry.b_seat_m: 1.448168
  geometry.b_e_m: 1.324018
  geometry.b_a1_m: 1.150453
  geometry.trailer_cg_loaded_m: 6.110695
  cab_mounts.rear_k_N_per_m: 118598.19509
  mass.trailer_loaded_kg: 25645.014386
  suspension.axle4_c_N_s_per_m: 35883.183312
  mass.trailer_loaded_pitch_inertia_kg_m2: 515314.000262
  geometry.b_fw_m: 5.574975
  mass.tractor_frame_pitch_inertia_kg_m2: 13634.483736
  mass.axle2_kg: 998.948148
  cab_mounts.full_front_k_N_per_m: 196081.692869
  cab_mounts.full_rear_k_N_per_m: 145230.959724
  cab_mounts.full_rear_c_N_s_per_m: 4270.341091
  cab_mounts.full_front_c_N_s_per_m: 13410.163915
  geometry.b_a4_m: 12.18216
  mass.axle1_kg: 545.315105
  geometry.b_a5_m: 13.40216
  suspension.axle5_c_N_s_per_m: 35883.183312
  mass.axle3_kg: 998.948148
- mass.seat_kg: 140.330478
  geometry.h1_m: 0.858312
  geometry.b_seat_m: 1.458196
  geometry.b_e_m: 1.346328
  geometry.b_a1_m: 1.108801
  geometry.trailer_cg_loaded_m: 6.050688
  cab_mounts.rear_k_N_per_m: 104898.259418
  mass.trailer_loaded_kg: 25807.942716
  suspension.axle4_c_N_s_per_m: 39939.420525
  mass.trailer_loaded_pitch_inertia_kg_m2: 541352.710157
  geometry.b_fw_m: 5.530106
  mass.tractor_frame_pitch_inertia_kg_m2: 15541.431219
  mass.axle2_kg: 857.589594
  cab_mounts.full_front_k_N_per_m: 200874.286174
  cab_mounts.full_rear_k_N_per_m: 123722.7609
  cab_mounts.full_rear_c_N_s_per_m: 5702.436881
  cab_mounts.full_front_c_N_s_per_m: 4571.906289
  geometry.b_a4_m: 12.320194
  mass.axle1_kg: 658.205765
  geometry.b_a5_m: 13.540194
  suspension.axle5_c_N_s_per_m: 39939.420525
  mass.axle3_kg: 857.589594
- mass.seat_kg: 142.827859
  geometry.h1_m: 0.905997
  geometry.b_seat_m: 1.413743
  geometry.b_e_m: 1.495263
  geometry.b_a1_m: 1.100127
  geometry.trailer_cg_loaded_m: 6.073762
  cab_mounts.rear_k_N_per_m: 136446.924543
  mass.trailer_loaded_kg: 25651.793727
  suspension.axle4_c_N_s_per_m: 36083.426181
  mass.trailer_loaded_pitch_inertia_kg_m2: 608999.306447
  geometry.b_fw_m: 5.567481
  mass.tractor_frame_pitch_inertia_kg_m2: 11907.066572
  mass.axle2_kg: 969.927581
  cab_mounts.full_front_k_N_per_m: 409139.056176
  cab_mounts.full_rear_k_N_per_m: 77879.257697
  cab_mounts.full_rear_c_N_s_per_m: 3891.665816
  cab_mounts.full_front_c_N_s_per_m: 9118.263457
  geometry.b_a4_m: 12.22723
  mass.axle1_kg: 569.012424
  geometry.b_a5_m: 13.44723
  suspension.axle5_c_N_s_per_m: 36083.426181
  mass.axle3_kg: 969.927581
- mass.seat_kg: 143.081856
  geometry.h1_m: 0.866543
  geometry.b_seat_m: 1.452508
  geometry.b_e_m: 1.43193
  geometry.b_a1_m: 1.167189
  geometry.trailer_cg_loaded_m: 6.0018
  cab_mounts.rear_k_N_per_m: 101681.620693
  mass.trailer_loaded_kg: 25673.945885
  suspension.axle4_c_N_s_per_m: 39412.133312
  mass.trailer_loaded_pitch_inertia_kg_m2: 520949.167199
  geometry.b_fw_m: 5.483645
  mass.tractor_frame_pitch_inertia_kg_m2: 13080.137787
  mass.axle2_kg: 962.779175
  cab_mounts.full_front_k_N_per_m: 236687.444018
  cab_mounts.full_rear_k_N_per_m: 149804.241605
  cab_mounts.full_rear_c_N_s_per_m: 4728.737825
  cab_mounts.full_front_c_N_s_per_m: 14889.668358
  geometry.b_a4_m: 12.248676
  mass.axle1_kg: 589.463587
  geometry.b_a5_m: 13.468676
  suspension.axle5_c_N_s_per_m: 39412.133312
  mass.axle3_kg: 962.779175
- mass.seat_kg: 140.939498
  geometry.h1_m: 0.884443
  geometry.b_seat_m: 1.42317
  geometry.b_e_m: 1.371343
  geometry.b_a1_m: 1.142525
  geometry.trailer_cg_loaded_m: 6.113832
  cab_mounts.rear_k_N_per_m: 117000.281508
  mass.trailer_loaded_kg: 25589.256323
  suspension.axle4_c_N_s_per_m: 37187.233522
  mass.trailer_loaded_pitch_inertia_kg_m2: 552533.04328
  geometry.b_fw_m: 5.492449
  mass.tractor_frame_pitch_inertia_kg_m2: 14861.495472
  mass.axle2_kg: 982.528454
  cab_mounts.full_front_k_N_per_m: 297365.16432
  cab_mounts.full_rear_k_N_per_m: 70244.781631
  cab_mounts.full_rear_c_N_s_per_m: 5520.33633
  cab_mounts.full_front_c_N_s_per_m: 7296.533166
  geometry.b_a4_m: 12.375176
  mass.axle1_kg: 573.70067
  geometry.b_a5_m: 13.595176
  suspension.axle5_c_N_s_per_m: 37187.233522
  mass.axle3_kg: 982.528454
- mass.seat_kg: 135.663665
  geometry.h1_m: 0.866601
  geometry.b_seat_m: 1.457174
  geometry.b_e_m: 1.383461
  geometry.b_a1_m: 1.132636
  geometry.trailer_cg_loaded_m: 6.101775
  cab_mounts.rear_k_N_per_m: 120460.962885
  mass.trailer_loaded_kg: 25598.940449
  suspension.axle4_c_N_s_per_m: 37674.302413
  mass.trailer_loaded_pitch_inertia_kg_m2: 578999.006462
  geometry.b_fw_m: 5.617362
  mass.tractor_frame_pitch_inertia_kg_m2: 11586.548114
  mass.axle2_kg: 1004.813816
  cab_mounts.full_front_k_N_per_m: 433260.251922
  cab_mounts.full_rear_k_N_per_m: 77361.642607
  cab_mounts.full_rear_c_N_s_per_m: 3939.152098
  cab_mounts.full_front_c_N_s_per_m: 10460.276312
  geometry.b_a4_m: 12.493877
  mass.axle1_kg: 575.981145
  geometry.b_a5_m: 13.713877
  suspension.axle5_c_N_s_per_m: 37674.302413
  mass.axle3_kg: 1004.813816
- mass.seat_kg: 134.437817
  geometry.h1_m: 0.849386
  geometry.b_seat_m: 1.495818
  geometry.b_e_m: 1.492072
  geometry.b_a1_m: 1.15941
  geometry.trailer_cg_loaded_m: 6.120573
  cab_mounts.rear_k_N_per_m: 96838.501314
  mass.trailer_loaded_kg: 25625.308449
  suspension.axle4_c_N_s_per_m: 38870.757024
  mass.trailer_loaded_pitch_inertia_kg_m2: 600703.250804
  geometry.b_fw_m: 5.554583
  mass.tractor_frame_pitch_inertia_kg_m2: 12347.085841
  mass.axle2_kg: 1030.936029
  cab_mounts.full_front_k_N_per_m: 384572.671222
  cab_mounts.full_rear_k_N_per_m: 95831.984174
  cab_mounts.full_rear_c_N_s_per_m: 4826.549786
  cab_mounts.full_front_c_N_s_per_m: 9400.666221
  geometry.b_a4_m: 12.412634
  mass.axle1_kg: 498.860109
  geometry.b_a5_m: 13.632634
  suspension.axle5_c_N_s_per_m: 38870.757024
  mass.axle3_kg: 1030.936029
- mass.seat_kg: 144.637654
  geometry.h1_m: 0.867098
  geometry.b_seat_m: 1.499622
  geometry.b_e_m: 1.402095
  geometry.b_a1_m: 1.118861
  geometry.trailer_cg_loaded_m: 6.07297
  cab_mounts.rear_k_N_per_m: 111770.796469
  mass.trailer_loaded_kg: 25745.076519
  suspension.axle4_c_N_s_per_m: 39706.09226
  mass.trailer_loaded_pitch_inertia_kg_m2: 563489.221075
  geometry.b_fw_m: 5.533202
  mass.tractor_frame_pitch_inertia_kg_m2: 14211.529926
  mass.axle2_kg: 868.472328
  cab_mounts.full_front_k_N_per_m: 392882.703448
  cab_mounts.full_rear_k_N_per_m: 130140.188463
  cab_mounts.full_rear_c_N_s_per_m: 4862.30632
  cab_mounts.full_front_c_N_s_per_m: 16929.858439
  geometry.b_a4_m: 12.467019
  mass.axle1_kg: 681.075336
  geometry.b_a5_m: 13.687019
  suspension.axle5_c_N_s_per_m: 39706.09226
  mass.axle3_kg: 868.472328
- mass.seat_kg: 126.495192
  geometry.h1_m: 0.836766
  geometry.b_seat_m: 1.496688
  geometry.b_e_m: 1.508171
  geometry.b_a1_m: 1.115856
  geometry.trailer_cg_loaded_m: 6.040323
  cab_mounts.rear_k_N_per_m: 80197.917257
  mass.trailer_loaded_kg: 25665.654583
  suspension.axle4_c_N_s_per_m: 37717.172875
  mass.trailer_loaded_pitch_inertia_kg_m2: 581983.566744
  geometry.b_fw_m: 5.551132
  mass.tractor_frame_pitch_inertia_kg_m2: 13743.484896
  mass.axle2_kg: 972.106747
  cab_mounts.full_front_k_N_per_m: 127181.492088
  cab_mounts.full_rear_k_N_per_m: 138242.58206
  cab_mounts.full_rear_c_N_s_per_m: 4998.036476
  cab_mounts.full_front_c_N_s_per_m: 7561.900086
  geometry.b_a4_m: 12.362405
  mass.axle1_kg: 587.323954
  geometry.b_a5_m: 13.582405
  suspension.axle5_c_N_s_per_m: 37717.172875
  mass.axle3_kg: 972.106747
