statechart: jar_unscrew
version: 1
description: >-
  The jar-unscrew task of the seed (bimanual-jar-opening, Secs. I and VI): a person hands the
  jar over; the right hand takes it by the lid, passes it to the left hand at a hand-over pose,
  grasps the lid again where vision now sees it, unscrews it by cycling the finger manifold and
  lifts it off. The robot speaks when it cannot see the jar, and ends every failure in a named
  state with a spoken reason.
data:
  tries: 0
  max_tries: 2
  cycles: 0
  max_cycles: 40
  # The lid's turn (rad) and rise (m) on the jar, as vision measures them.
  lid_turn_rad: 0.0
  lid_rise_m: 0.0
  turn_before_rad: 0.0
  unscrewing: false
  # Less turn than this over a cycle is no progress (rad: 6 degrees).
  min_turn_rad: 0.1
  # The lid is free of the thread when, over a cycle, it turned `moved_rad` or more and its
  # height changed by less than `free_slope` of what the thread gave so far (lid_rise_m /
  # lid_turn_rad) for that turn: on the thread a lid that turns, either way, rises or sinks.
  # Only after it rose `thread_rise_m` on the thread (m). Lifted off: `lifted_rise_m` (m).
  thread_rise_m: 0.002
  moved_rad: 0.3
  free_slope: 0.3
  lifted_rise_m: 0.02
  # The lid's turn (rad) and rise (m) seen over the current cycle: least and most.
  turn_lo: 0.0
  turn_hi: 0.0
  rise_lo: 0.0
  rise_hi: 0.0
  stalled: 0
  max_stalled: 2
  stall_regrasps: 0
  max_stall_regrasps: 3
  lid_grasps: 0
  max_lid_grasps: 3
  grasps: 0
  max_grasps: 3
  reason: "''"
states:
  greet:
    entry: [ { say: "Hello. Please hand me the jar." } ]
    always: wait_for_jar

  # 1. Wait until vision sees the jar in the person's hand.
  wait_for_jar:
    on:
      vision.jar.visible: take_jar
    after:
      10s: { target: wait_for_jar, actions: [ { say: "I cannot see the jar. Please hold it up in front of me." } ] }

  # 2. The right hand takes the jar by its lid (`lid`: the precision grasp and the ring finger,
  #    which carries the jar). Vision watches the jar while the arm reaches: lost, the robot
  #    says so and waits; moved, it says so and plans the reach again.
  take_jar:
    initial: reach_lid
    entry:
      - { assign: { tries: "tries + 1" } }
      - { send: { event: reaching, target: vision, data: { object: "'jar'", reaching: true } } }
    exit:
      - { send: { event: reaching, target: vision, data: { object: "'jar'", reaching: false } } }
    on:
      done.state.take_jar: right_holds_jar
      vision.jar.lost: { target: jar_lost }
      vision.jar.moved:
        - { guard: "tries < max_tries", target: take_jar, actions: [ { say: "The jar moved. Let me look again." } ] }
        - { target: failed_moving, actions: [ { assign: { reason: "'the jar kept moving'" } } ] }
    states:
      reach_lid:
        invoke:
          skill: arm.reach_grasp
          with: { side: right, object: lid, grasp: lid, grasp_point_m: [0.0, 0.0, 0.01], strategy: search }
          timeout: 60s
        on_done: grasp_lid
        on_error: { target: failed_reach, actions: [ { assign: { reason: "event.data.error" } } ] }
      grasp_lid:
        entry: [ { assign: { grasps: "grasps + 1" } } ]
        invoke:
          skill: hand.grasp
          node: hand/right
          with: { prototype: lid }
          timeout: 20s
        on_done: holding_lid
        on_error:
          - { guard: "grasps < max_grasps", target: reopen, actions: [ { log: { label: regrasp, expr: "event.data.error" } } ] }
          - { target: failed_grasp, actions: [ { assign: { reason: "event.data.error" } } ] }
      # The fingers did not hold: open to the pre-shape and close again.
      reopen:
        invoke:
          skill: hand.open
          node: hand/right
          with: { prototype: lid }
          timeout: 20s
        on_done: grasp_lid
        on_error: { target: failed_grasp, actions: [ { assign: { reason: "event.data.error" } } ] }
      holding_lid: { final: true }

  jar_lost:
    entry: [ { say: "I cannot see the jar any more. I will wait." } ]
    on:
      vision.jar.visible: take_jar
    after:
      20s: { target: failed_lost, actions: [ { assign: { reason: "'the jar stayed out of sight'" } } ] }

  # 3.-4. The right hand holds the jar by its lid: the person lets go; both arms to the
  #    hand-over; the left hand takes the body. Should the jar slip out of the right hand's
  #    grip, the hand server says so (`hand.right.grip.lost`).
  right_holds_jar:
    initial: wait_let_go
    on:
      hand.right.grip.lost: { target: failed_dropped, actions: [ { assign: { reason: "'the jar slipped out of the right hand'" } } ] }
    states:
      wait_let_go:
        entry: [ { say: "I have it. You can let go." } ]
        after:
          2s: handover
      handover:
        invoke:
          skill: arm.handover
          with: { holder: right, object: jar, mode: flexible, grasp: cup, grasp_point_m: [0.0, 0.0, 0.045] }
          timeout: 90s
        on_done: grasp_body
        on_error: { target: failed_handover, actions: [ { assign: { reason: "event.data.error" } } ] }
      grasp_body:
        invoke:
          skill: hand.grasp
          node: hand/left
          with: { prototype: cup }
          timeout: 20s
        on_done: left_holds_jar
        on_error: { target: failed_grasp, actions: [ { assign: { reason: "event.data.error" } } ] }

  # 5.-6. The left hand holds the jar from here on (`hand.left.grip.lost` if it slips out).
  #    Vision measures the lid's turn on the jar and its rise (`vision.lid.turned`, since the
  #    gauge's last reset): the end of unscrewing is seen, not counted.
  left_holds_jar:
    initial: release_lid
    on:
      hand.left.grip.lost: { target: failed_dropped, actions: [ { assign: { reason: "'the jar slipped out of the left hand'" } } ] }
      vision.lid.turned:
        actions:
          - assign:
              lid_turn_rad: "event.data.turn_rad"
              lid_rise_m: "event.data.rise_m"
              turn_lo: "min(turn_lo, event.data.turn_rad)"
              turn_hi: "max(turn_hi, event.data.turn_rad)"
              rise_lo: "min(rise_lo, event.data.rise_m)"
              rise_hi: "max(rise_hi, event.data.rise_m)"
    states:
      # The flat hand: the precision pre-shape leaves the thumb on the lid, and the retracting
      # arm would lift the jar out of the left hand with it.
      release_lid:
        invoke:
          skill: hand.open
          node: hand/right
          with: {}
          timeout: 20s
        on_done: retract_right
        on_error: { target: failed_grasp, actions: [ { assign: { reason: "event.data.error" } } ] }
      retract_right:
        invoke:
          skill: arm.retract
          with: { side: right }
          timeout: 60s
        on_done: stand_jar
        on_error: { target: failed_reach, actions: [ { assign: { reason: "event.data.error" } } ] }
      # The jar settled into the cup tilted by the palm's pitch: the left arm stands it up where
      # vision sees it, leaning 20 degrees into the cup's fingers (upright, it stood on a level
      # palm with nothing holding it there and tipped back off it).
      stand_jar:
        invoke:
          skill: arm.upright
          with: { side: left, object: jar, lean_rad: 0.35 }
          timeout: 30s
        on_done: relocalise
        on_error: { target: failed_reach, actions: [ { assign: { reason: "event.data.error" } } ] }

      # 5. Vision localises the lid again (the hand-over moved it); the right hand grasps it there.
      relocalise:
        after:
          1s: regrasp_lid
      regrasp_lid:
        invoke:
          skill: arm.reach_grasp
          with: { side: right, object: lid, grasp: precision, grasp_point_m: [0.0, 0.0, 0.01], strategy: search }
          timeout: 60s
        on_done: close_on_lid
        on_error: { target: failed_reach, actions: [ { assign: { reason: "event.data.error" } } ] }
      close_on_lid:
        entry: [ { assign: { lid_grasps: "lid_grasps + 1" } } ]
        invoke:
          skill: hand.grasp
          node: hand/right
          with: { prototype: precision }
          timeout: 20s
        on_done:
          - { guard: "unscrewing", target: unscrew }
          - { target: start_unscrew }
        on_error:
          - { guard: "lid_grasps < max_lid_grasps", target: reopen_on_lid, actions: [ { log: { label: regrasp, expr: "event.data.error" } } ] }
          - { target: failed_grasp, actions: [ { assign: { reason: "event.data.error" } } ] }
      # The fingers missed the lid: the jar moved in the cup while the arm reached (or a finger
      # pushed it). Open, back off and reach the lid where vision sees it now.
      reopen_on_lid:
        invoke:
          skill: hand.open
          node: hand/right
          with: {}
          timeout: 20s
        on_done: back_off_lid
        on_error: { target: failed_grasp, actions: [ { assign: { reason: "event.data.error" } } ] }

      # 6. Unscrew by cycling the manifold, each cycle judged by what vision saw the lid do.
      start_unscrew:
        entry:
          - { send: { event: reset_gauge, target: vision, data: { object: "'lid'" } } }
          - { assign: { unscrewing: true, lid_turn_rad: 0.0, lid_rise_m: 0.0 } }
        always: unscrew
      unscrew:
        entry:
          - assign:
              cycles: "cycles + 1"
              turn_before_rad: "lid_turn_rad"
              turn_lo: "lid_turn_rad"
              turn_hi: "lid_turn_rad"
              rise_lo: "lid_rise_m"
              rise_hi: "lid_rise_m"
        invoke:
          skill: hand.ukr_cycle
          node: hand/right
          with: { radius_m: 0.03, speed: 0.2, cycles: 1 }
          timeout: 30s
        on_done: settle
        on_error: { target: failed_unscrew, actions: [ { assign: { reason: "event.data.error" } } ] }
      # The last frames of the cycle reach the chart; the cycle's turn (its "gear ratio":
      # lid turns per manifold cycle) goes to the log.
      settle:
        after:
          500ms: judge
        exit: [ { log: { label: lid_turns_per_cycle, expr: "(lid_turn_rad - turn_before_rad) / 6.2831853" } } ]
      judge:
        always:
          - { guard: "lid_rise_m >= thread_rise_m && lid_turn_rad > 1.0 && turn_hi - turn_lo >= moved_rad && rise_hi - rise_lo < free_slope * lid_rise_m / lid_turn_rad * (turn_hi - turn_lo)", target: take_free_lid }
          - { guard: "lid_turn_rad - turn_before_rad >= min_turn_rad && cycles < max_cycles", target: unscrew, actions: [ { assign: { stalled: 0 } } ] }
          - { guard: "lid_turn_rad - turn_before_rad >= min_turn_rad", target: failed_unscrew, actions: [ { assign: { reason: "'the lid turned but did not come free'" } }, { say: "The lid turns, but it does not come free." } ] }
          - { guard: "stalled + 1 < max_stalled && cycles < max_cycles", target: unscrew, actions: [ { assign: { stalled: "stalled + 1" } } ] }
          - { guard: "stall_regrasps < max_stall_regrasps && cycles < max_cycles", target: regrasp_stalled, actions: [ { assign: { stalled: 0, stall_regrasps: "stall_regrasps + 1" } } ] }
          - { target: failed_unscrew, actions: [ { assign: { reason: "'the lid does not turn'" } }, { say: "The lid does not turn." } ] }
      # No progress over `max_stalled` cycles: the fingers may have slipped on the lid: open,
      # reach the lid where vision sees it now, grasp it again (`max_lid_grasps` anew), go on.
      regrasp_stalled:
        entry: [ { say: "The lid is stuck. Let me take it again." }, { assign: { lid_grasps: 0 } } ]
        invoke:
          skill: hand.open
          node: hand/right
          with: {}
          timeout: 20s
        on_done: back_off_lid
        on_error: { target: failed_grasp, actions: [ { assign: { reason: "event.data.error" } } ] }
      # The hand's fingers are within the planner's clearance of the jar where they turned the
      # lid: the arm backs off (straight up from the lid first) before it reaches again.
      back_off_lid:
        invoke:
          skill: arm.retract
          with: { side: right }
          timeout: 60s
        on_done: relocalise
        on_error: { target: failed_reach, actions: [ { assign: { reason: "event.data.error" } } ] }
      # The lid is free: the cycle ends with the fingers open; close them on it, lift it off
      # with the hand, and see it above the jar.
      take_free_lid:
        entry: [ { say: "The lid is loose." } ]
        invoke:
          skill: hand.grasp
          node: hand/right
          with: { prototype: precision }
          timeout: 20s
        on_done: lift
        on_error: { target: failed_unscrew, actions: [ { assign: { reason: "event.data.error" } } ] }
      # Straight up out of the palm, 6 cm, slowly: the lid comes off the jar's neck.
      lift:
        invoke:
          skill: arm.retract
          with: { side: right, back_off_m: 0.06, speed_scale: 0.3 }
          timeout: 60s
        on_done: check_lifted
        on_error: { target: failed_unscrew, actions: [ { assign: { reason: "event.data.error" } } ] }
      check_lifted:
        after:
          1s:
            - { guard: "lid_rise_m >= lifted_rise_m", target: opened }
            - { target: failed_unscrew, actions: [ { assign: { reason: "'the lid stayed on the jar'" } }, { say: "The lid stayed on the jar." } ] }

  opened:
    entry: [ { say: "The jar is open." } ]
    final: success

  failed_reach:
    entry: [ { say: "I cannot reach the lid." }, { log: { label: reason, expr: reason } } ]
    final: failure
  failed_grasp:
    entry: [ { say: "I could not grasp it." }, { log: { label: reason, expr: reason } } ]
    final: failure
  failed_handover:
    entry: [ { say: "I cannot pass the jar to my other hand." }, { log: { label: reason, expr: reason } } ]
    final: failure
  failed_moving:
    entry: [ { say: "The jar keeps moving. Please hold it still." }, { log: { label: reason, expr: reason } } ]
    final: failure
  failed_lost:
    entry: [ { say: "I lost sight of the jar." }, { log: { label: reason, expr: reason } } ]
    final: failure
  failed_unscrew:
    entry: [ { say: "I could not open the jar." }, { log: { label: reason, expr: reason } } ]
    final: failure
  failed_dropped:
    entry: [ { say: "I dropped the jar." }, { log: { label: reason, expr: reason } } ]
    final: failure
