# Grasp prototypes of the Shadow hand (seed, Sec. III): a pre-shape, a target posture and the
# object's pose in the palm frame (m, rad; fingers along +z, palm normal -y, thumb on +x for
# the right hand). The grasp closes each listed finger from the pre-shape towards the target
# until its fingertip force reaches force_threshold_n; it holds when at least
# min_touching_fingers fingers do. Joint angles in degrees; joints not named are 0.
# `object` is the nominal object of the prototype (used by tests and the kinematic hand).
prototypes:
  power:
    description: >-
      whole-hand grasp of a jar body from the side, carrying it: palm against the body, the
      four fingers curled under its base, the thumb across its side
    fingers: [thumb, index, middle, ring, little]
    pre_shape_deg: {THJ4: 10}
    # Fingers: J3 90 under the base, J2 = J1 60 curling up into it. The thumb (THJ5 30,
    # THJ4 70) lies across the body's side, towards the fingers.
    target_deg: {FFJ3: 90, FFJ2: 60, FFJ1: 60, MFJ3: 90, MFJ2: 60, MFJ1: 60,
                 RFJ3: 90, RFJ2: 60, RFJ1: 60, LFJ3: 90, LFJ2: 60, LFJ1: 60,
                 THJ5: 30, THJ4: 70, THJ2: 20, THJ1: 40}
    # The jar body's centre: 5.5 cm in front of the palm (its 3.2 cm half-depth, the palm's
    # 2 cm, 3 mm clear), 3.5 cm along the fingers, so that its base (4.5 cm below the
    # centre) is 1.5 cm short of the knuckles.
    # The object frame is the jar's (objects.yaml: x through its front, z up its axis) at the
    # body's centre: its front (x) towards the palm's face, its axis against the fingers
    # (they point down along it to the base).
    palm_from_object: {xyz_m: [0.0, -0.055, 0.035], rpy_rad: [3.1415927, 0.0, -1.5707963]}
    force_threshold_n: 1.0
    min_touching_fingers: 3
    # Once the fingers touch, close 5 degrees further: the grip that carries the jar
    # (15 lifts it 1.2 cm and tilts it 10-21 deg, 30 tips it over; docs/hand.md).
    squeeze_deg: 5
    object: {cylinder: {radius_m: 0.032, half_length_m: 0.045}}
  pinch:
    description: thumb against index fingertip, for small objects
    fingers: [thumb, index]
    pre_shape_deg: {FFJ4: -2.3, FFJ3: 23.6, FFJ2: 23.7, FFJ1: 23.7, MFJ3: 40, MFJ2: 35, MFJ1: 35,
                    THJ5: -8.8, THJ4: 48.5, THJ3: -1.4, THJ2: 18.0, THJ1: 81.5}
    target_deg: {FFJ4: 7.9, FFJ3: 18.6, FFJ2: 47.5, FFJ1: 47.5, MFJ3: 40, MFJ2: 35, MFJ1: 35,
                 THJ5: 25.2, THJ4: 55.1, THJ3: -0.1, THJ2: 9.1, THJ1: 43.4}
    palm_from_object: {xyz_m: [0.02884, -0.061, 0.11976]}
    force_threshold_n: 0.5
    min_touching_fingers: 2
    object: {sphere: {radius_m: 0.013}}
  precision:
    description: thumb, index and middle fingertips on the rim of a lid (the cap-turning grip)
    fingers: [thumb, index, middle]
    pre_shape_deg: {FFJ4: -2.3, FFJ3: 23.6, FFJ2: 23.7, FFJ1: 23.7, MFJ4: 5.6, MFJ3: 20.9, MFJ2: 29.7,
                    MFJ1: 29.7, THJ5: -8.8, THJ4: 48.5, THJ3: -1.4, THJ2: 18.0, THJ1: 81.5}
    target_deg: {FFJ4: 7.9, FFJ3: 18.6, FFJ2: 47.5, FFJ1: 47.5, MFJ4: -4.8, MFJ3: 19.6, MFJ2: 50.4,
                 MFJ1: 50.4, THJ5: 25.2, THJ4: 55.1, THJ3: -0.1, THJ2: 9.1, THJ1: 43.4}
    # The lid's axis along the palm's normal, its top face towards the palm (a lid seen by
    # vision has z out of its top face).
    palm_from_object: {xyz_m: [0.021, -0.061, 0.119], rpy_rad: [-1.5707963, 0.0, 0.0]}
    force_threshold_n: 1.0
    min_touching_fingers: 3
    # A finger stopped at its first touch relaxes below the threshold on the simulated hand;
    # 10 degrees further press each with 2.4-3.6 N on 2.5-3.4 cm lids on a stand and 1-5 N
    # on the arm-mounted hand, enough to carry the jar by its lid when the person lets go
    # (tests/hand/sim.rs, tests/sim/arm_lid_grasp.rs).
    squeeze_deg: 15
    object: {cylinder: {radius_m: 0.025, half_length_m: 0.01}}
  lid:
    description: >-
      the grasp that carries a jar by its lid: the precision grasp's thumb, index and middle
      fingertips on the rim, and the ring finger beside the middle one
    fingers: [thumb, index, middle, ring]
    pre_shape_deg: {FFJ4: -2.3, FFJ3: 23.6, FFJ2: 23.7, FFJ1: 23.7, MFJ4: 5.6, MFJ3: 20.9, MFJ2: 29.7,
                    MFJ1: 29.7, RFJ3: 20.9, RFJ2: 29.7, RFJ1: 29.7,
                    THJ5: -8.8, THJ4: 48.5, THJ3: -1.4, THJ2: 18.0, THJ1: 81.5}
    # The ring finger closes as the middle one, turned 15 degrees towards it (RFJ4): its
    # fingertip meets the rim beside the middle's. The thumb against two fingertips side by
    # side is nearly a pinch, about whose line the hanging jar turns: the grip holds 0.09 N m
    # about it, the jar's weight 0.2 N m x sin(tilt), and a hand-over's start swung the jar
    # out of it at 4 of 10 seeds. With the ring finger none fell.
    target_deg: {FFJ4: 7.9, FFJ3: 18.6, FFJ2: 47.5, FFJ1: 47.5, MFJ4: -4.8, MFJ3: 19.6, MFJ2: 50.4,
                 MFJ1: 50.4, RFJ4: 15, RFJ3: 19.6, RFJ2: 50.4, RFJ1: 50.4,
                 THJ5: 25.2, THJ4: 55.1, THJ3: -0.1, THJ2: 9.1, THJ1: 43.4}
    palm_from_object: {xyz_m: [0.021, -0.061, 0.119], rpy_rad: [-1.5707963, 0.0, 0.0]}
    force_threshold_n: 1.0
    min_touching_fingers: 3
    squeeze_deg: 15
    object: {cylinder: {radius_m: 0.025, half_length_m: 0.01}}
  wrap:
    description: >-
      the hand-over grasp of a jar body held by its lid: the palm against the body's back, the
      four fingers wrapped round it across its width, the thumb along its axis
    fingers: [thumb, index, middle, ring, little]
    pre_shape_deg: {THJ4: 10}
    target_deg: {FFJ3: 90, FFJ2: 60, FFJ1: 60, MFJ3: 90, MFJ2: 60, MFJ1: 60,
                 RFJ3: 90, RFJ2: 60, RFJ1: 60, LFJ3: 90, LFJ2: 60, LFJ1: 60,
                 THJ5: 30, THJ4: 70, THJ2: 20, THJ1: 40}
    # The object frame is the jar's at the body's centre: its back (-x) against the palm's
    # face, 5.5 cm in front of the palm (the 3.2 cm half-depth, the palm's 2 cm, 3 mm clear),
    # 6.5 cm along the fingers, so that they curl round it from the knuckles (all five touch
    # there on the kinematic hand; at 3.5 cm the thumb misses); its width (y) along the
    # fingers, against them (-z); its axis (z) along the thumb (x). The hand's object is a
    # cylinder of the body's half-depth.
    palm_from_object: {xyz_m: [0.0, -0.055, 0.065], rpy_rad: [-1.5707963, 0.0, -1.5707963]}
    force_threshold_n: 1.0
    min_touching_fingers: 3
    squeeze_deg: 5
    object: {cylinder: {radius_m: 0.032, half_length_m: 0.045}}
  cup:
    description: >-
      the hand-over grasp of a jar body held by its lid from above: the hand under it, palm
      up, the jar standing on the palm, the palm pitched 25 degrees towards the fingertips so
      that the jar's weight seats it against the four fingers curled up round its side; the
      thumb raised and the little finger's side cupped, the walls either side of it
    fingers: [index, middle, ring, little]
    pre_shape_deg: {THJ4: 10}
    # Beside the four fingers, which close until they touch: the thumb goes up out of the
    # palm (THJ4 70) to stand by the jar's side at the wrist's end, the palm cups on the little
    # finger's side (LFJ5 40), and the outer fingers turn in (FFJ4, LFJ4): without these walls
    # the jar crept sideways off the palm once it stood alone on it (the lid turned with it
    # held at 1 of 10 seeds; with them at 3 to 4: docs/notes/2026-12-25-the-grip-chain.md).
    target_deg: {FFJ3: 80, FFJ2: 45, FFJ1: 45, MFJ3: 80, MFJ2: 45, MFJ1: 45,
                 RFJ3: 80, RFJ2: 45, RFJ1: 45, LFJ3: 80, LFJ2: 45, LFJ1: 45,
                 THJ4: 70, LFJ5: 40, FFJ4: 8, LFJ4: 10}
    # The object frame is the jar's at the body's centre (4.5 cm above its base): its axis out
    # of the palm's face (-y), pitched 25 degrees towards the wrist, so that the fingertips
    # (+z) are downhill; the centre 5.7 cm along the fingers (the base's downhill edge 1 cm
    # short of the knuckles) and 7.7 cm in front of the palm (the base on the palm's face).
    palm_from_object: {xyz_m: [0.0, -0.0773, 0.057], rpy_rad: [3.1415927, -1.134464, -1.5707963]}
    # The jar rests on the palm: the fingers only have to stop it sliding, and a gentle touch
    # does not push it off the palm before the other hand lets go.
    force_threshold_n: 0.3
    min_touching_fingers: 2
    squeeze_deg: 0
    # Aimed at the jar as if it stood upright on its base, whatever its tilt hanging from the
    # other hand.
    upright: true
    # As the other hand lets go, the jar settles onto the palm (13-15 mm, tilting by the
    # palm's pitch) and the fingertips may lift off it for most of a second.
    lost_after_s: 1.5
    object: {cylinder: {radius_m: 0.032, half_length_m: 0.045}}
