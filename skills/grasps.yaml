# Grasp prototypes of the Shadow hand (seed, Sec. III): a pre-shape, a target posture and the
# object's pose in the palm frame (m, rad; fingers along +z, palm normal -y, thumb on +x for
# the right hand). The grasp closes each listed finger from the pre-shape towards the target
# until its fingertip force reaches force_threshold_n; it holds when at least
# min_touching_fingers fingers do. Joint angles in degrees; joints not named are 0.
# `object` is the nominal object of the prototype (used by tests and the kinematic hand).
prototypes:
  power:
    description: whole-hand wrap around a jar body or a large lid, thumb opposing the fingers
    fingers: [thumb, index, middle, ring, little]
    pre_shape_deg: {THJ5: 0, THJ4: 10, LFJ5: 10}
    target_deg: {FFJ3: 74.5, FFJ2: 80.2, FFJ1: 68.8, MFJ3: 74.5, MFJ2: 80.2, MFJ1: 68.8,
                 RFJ3: 74.5, RFJ2: 80.2, RFJ1: 68.8, LFJ5: 28.6, LFJ3: 74.5, LFJ2: 80.2, LFJ1: 68.8,
                 THJ5: 51.6, THJ4: 68.8, THJ2: 28.6, THJ1: 57.3}
    palm_from_object: {xyz_m: [0.0, -0.045, 0.13], rpy_rad: [0.0, 1.5707963, 0.0]}
    force_threshold_n: 1.0
    min_touching_fingers: 3
    # Once the fingers touch, close 20 degrees further: the grip that carries the jar.
    squeeze_deg: 20
    object: {cylinder: {radius_m: 0.035, half_length_m: 0.08}}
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
    palm_from_object: {xyz_m: [0.021, -0.061, 0.119], rpy_rad: [1.5707963, 0.0, 0.0]}
    force_threshold_n: 1.0
    min_touching_fingers: 3
    object: {cylinder: {radius_m: 0.025, half_length_m: 0.01}}
