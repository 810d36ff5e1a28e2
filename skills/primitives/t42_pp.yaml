hand: t42_pp
sizes:
- hand: t42_pp
  object_shape: cylinder
  object_diameter_m: 0.03
  source: experiment
  trials: 296
  k: 2
  k_selection: k-means++ (8 restarts) on standardised seed features; k in 2..=6 with the largest mean silhouette; clusters that are one primitive driven both ways pooled (PC1 lines within 30 deg, opposite mean motions)
  k_scores:
  - - 2
    - 0.34755177869297055
  - - 3
    - 0.3277969238262301
  - - 4
    - 0.22502739898084767
  - - 5
    - 0.24381597767159688
  - - 6
    - 0.25922928987485094
  grasp_motors:
  - 0.16425486280337587
  - 0.16425486280401017
  synergy_sets:
  - name: S1
    trials: 296
    mean:
    - 0.17428328938764315
    - 0.17973846686381897
    components:
    - - 0.723145527987016
      - -0.6906956966366444
    - - 0.6906956966366444
      - 0.723145527987016
    explained_variance:
    - 0.948823503462616
    - 0.05117649653738405
    ranges:
    - x_mm:
      - -38.396431762221134
      - 36.995623551774905
      y_mm:
      - -8.958626909270892
      - 0.0
      theta_deg:
      - -17.934114239858108
      - 17.839320776782696
      amplitude:
      - -0.224
      - 0.212
    - x_mm:
      - -0.2856289571372722
      - 0.03177194362269011
      y_mm:
      - -3.652252609461615
      - 0.16005669648966325
      theta_deg:
      - -0.165209362530391
      - 0.014350718314645504
      amplitude:
      - -0.008
      - 0.064
    clusters:
    - 0
    - 1
- hand: t42_pp
  object_shape: cylinder
  object_diameter_m: 0.05
  source: experiment
  trials: 300
  k: 2
  k_selection: k-means++ (8 restarts) on standardised seed features; k in 2..=6 with the largest mean silhouette; clusters that are one primitive driven both ways pooled (PC1 lines within 30 deg, opposite mean motions)
  k_scores:
  - - 2
    - 0.2912070535054431
  - - 3
    - 0.25537721044931916
  - - 4
    - 0.2556461399626972
  - - 5
    - 0.28706093514813896
  - - 6
    - 0.2557918809806381
  grasp_motors:
  - 0.12230518151697724
  - 0.12230518151630622
  synergy_sets:
  - name: S1
    trials: 300
    mean:
    - 0.13980711027549955
    - 0.13794619398386748
    components:
    - - -0.7027971400144386
      - 0.7113903147973872
    - - 0.7113903147973872
      - 0.7027971400144386
    explained_variance:
    - 0.8622565662764513
    - 0.13774343372354872
    ranges:
    - x_mm:
      - -29.190724382447108
      - 28.41214660535326
      y_mm:
      - -5.252238129755781
      - 0.0
      theta_deg:
      - -0.5828983457754265
      - 0.523593041544152
      amplitude:
      - -0.168
      - 0.17200000000000001
    - x_mm:
      - -0.008151067998609913
      - 0.10332710020038272
      y_mm:
      - -6.663458317262047
      - 0.12193276739490277
      theta_deg:
      - -0.00011272132698195794
      - 0.009408258380895327
      amplitude:
      - -0.008
      - 0.088
    clusters:
    - 0
    - 1
- hand: t42_pp
  object_shape: cylinder
  object_diameter_m: 0.07
  source: experiment
  trials: 300
  k: 2
  k_selection: k-means++ (8 restarts) on standardised seed features; k in 2..=6 with the largest mean silhouette; clusters that are one primitive driven both ways pooled (PC1 lines within 30 deg, opposite mean motions)
  k_scores:
  - - 2
    - 0.39299555475430525
  - - 3
    - 0.30567208271421914
  - - 4
    - 0.2718254350919387
  - - 5
    - 0.22865161474844475
  - - 6
    - 0.2015034188808005
  grasp_motors:
  - 0.08015760858246329
  - 0.08015760858220367
  synergy_sets:
  - name: S1
    trials: 188
    mean:
    - 0.07938228054881077
    - 0.11355534485657014
    components:
    - - 0.9302143647507626
      - -0.36701666939164374
    - - 0.36701666939164374
      - 0.9302143647507626
    explained_variance:
    - 0.6543636887183695
    - 0.3456363112816306
    ranges:
    - x_mm:
      - -3.5033398759815597
      - 14.086270484898519
      y_mm:
      - -2.3564783868255113
      - 0.035699517981713225
      theta_deg:
      - -2.2275006995535387
      - 0.6303268371210188
      amplitude:
      - -0.024
      - 0.088
    - x_mm:
      - -5.555067121151614
      - 0.5096283953424607
      y_mm:
      - -4.068879509493001
      - 0.07527049175014289
      theta_deg:
      - -0.09098938506896495
      - 0.8144434839920486
      amplitude:
      - -0.008
      - 0.076
    clusters:
    - 1
  - name: S2
    trials: 112
    mean:
    - 0.11388017705798405
    - 0.06339533534787878
    components:
    - - -0.6993804493164543
      - 0.7147495974912573
    - - 0.7147495974912573
      - 0.6993804493164543
    explained_variance:
    - 0.6972556219184202
    - 0.3027443780815799
    ranges:
    - x_mm:
      - -18.243635304798783
      - 18.147123521179026
      y_mm:
      - -2.0743842954263068
      - 0.0
      theta_deg:
      - -3.2166999296071035
      - 3.209924406141786
      amplitude:
      - -0.112
      - 0.112
    - x_mm:
      - -0.013885928050198986
      - 0.17755982881415763
      y_mm:
      - -6.343036438522493
      - 0.08180902831536607
      theta_deg:
      - -0.025616710558543063
      - 0.0024846266714313157
      amplitude:
      - -0.008
      - 0.088
    clusters:
    - 0
- hand: t42_pp
  object_shape: cylinder
  object_diameter_m: 0.09
  source: experiment
  trials: 299
  k: 2
  k_selection: k-means++ (8 restarts) on standardised seed features; k in 2..=6 with the largest mean silhouette; clusters that are one primitive driven both ways pooled (PC1 lines within 30 deg, opposite mean motions)
  k_scores:
  - - 2
    - 0.4895816166156854
  - - 3
    - 0.3511288493582927
  - - 4
    - 0.2137845176121445
  - - 5
    - 0.21536770072379907
  - - 6
    - 0.21992056605885682
  grasp_motors:
  - 0.035215315956206
  - 0.035215315957937116
  synergy_sets:
  - name: S1
    trials: 151
    mean:
    - 0.0544355991254268
    - 0.026910227595145875
    components:
    - - 0.9381657427410964
      - -0.34618642253422754
    - - 0.34618642253422754
      - 0.9381657427410964
    explained_variance:
    - 0.6667511043469591
    - 0.33324889565304094
    ranges:
    - x_mm:
      - -4.772351344726098
      - 7.538479461737222
      y_mm:
      - -0.6917771210099011
      - 0.015881932636463425
      theta_deg:
      - -2.1617175286829013
      - 1.4285199934890773
      amplitude:
      - -0.036000000000000004
      - 0.052000000000000005
    - x_mm:
      - -3.6606029009282106
      - 0.9788359245208552
      y_mm:
      - -1.3217699911120817
      - 0.057834925642180623
      theta_deg:
      - -0.29261237080284574
      - 1.0206400118631402
      amplitude:
      - -0.016
      - 0.052000000000000005
    clusters:
    - 0
  - name: S2
    trials: 148
    mean:
    - 0.0274670299718959
    - 0.05427875157871729
    components:
    - - -0.3196130224956578
      - 0.9475481601750858
    - - 0.9475481601750858
      - 0.3196130224956578
    explained_variance:
    - 0.6055495818283745
    - 0.39445041817162557
    ranges:
    - x_mm:
      - -7.459458023320013
      - 4.194513818921063
      y_mm:
      - -0.7153097501540473
      - 0.01795919795419265
      theta_deg:
      - -1.2541788167201786
      - 2.1355716695903157
      amplitude:
      - -0.032
      - 0.052000000000000005
    - x_mm:
      - -1.0388153191622025
      - 3.878421652289377
      y_mm:
      - -1.3005749470719334
      - 0.0567982623217167
      theta_deg:
      - -1.0819899653392258
      - 0.31047880994494637
      amplitude:
      - -0.016
      - 0.052000000000000005
    clusters:
    - 1
