<?xml version="1.0"?>
<!-- Approach, grasp, return to the dock and release one trolley. A failed
     approach or grasp backs up and retries (three attempts in all); a
     failed return backs up, waits 4 s (someone in the way gives way within
     about that), forgets what the map holds nearby that the newest scan
     sees through (someone who stood there) and re-plans (five more tries).
     A trolley
     that slips out of the gripper on the way (IsHolding turns false: the
     executive put it down where it fell, a seen trolley again) ends the
     cycle, and the next selection goes back for it, up to three slips. A
     trolley that is not where it was seen (TrolleyGone: in clear view and
     not detected; someone moved it) ends the approach and the cycle without
     failing it; found elsewhere, it is a new trolley. When
     all that fails the trolley is put off (MarkTrolleyFailed: put down where
     the robot stands if held, and gone back for later, at most
     selection.max_deferrals times: empty, the robot sees the floor the load
     hid) and then marked failed with its reason, and the mission moves on. -->
<root BTCPP_format="4">
  <BehaviorTree ID="CollectTrolley">
    <Fallback>
      <Sequence name="collect">
        <ReactiveSequence name="take_unless_gone">
          <Inverter><TrolleyGone target="{target}"/></Inverter>
          <!-- Held already (the tree started over with it in the gripper): straight to the dock. -->
          <Fallback name="held_or_take">
            <IsHolding/>
            <RetryUntilSuccessful num_attempts="3">
              <Fallback>
                <Sequence name="take">
                  <ApproachTrolley target="{target}"/>
                  <Grasp target="{target}"/>
                </Sequence>
                <ForceFailure><BackUp distance="1.0"/></ForceFailure>
              </Fallback>
            </RetryUntilSuccessful>
          </Fallback>
        </ReactiveSequence>
        <ReactiveSequence name="carry">
          <IsHolding/>
          <RecoveryNode number_of_retries="5">
            <ReturnToDock/>
            <Sequence name="clear_and_wait">
              <ForceSuccess>
                <Fallback><BackUp distance="0.5"/><DriveOnHeading distance="0.5"/></Fallback>
              </ForceSuccess>
              <Sleep msec="4000"/>
              <ClearMapAround radius="3.0"/>
            </Sequence>
          </RecoveryNode>
        </ReactiveSequence>
        <Release/>
        <ForceSuccess><BackUp distance="1.0"/></ForceSuccess>
      </Sequence>
      <TrolleySlipped target="{target}" max_slips="3"/>
      <TrolleyGone target="{target}"/>
      <Sequence name="give_up">
        <MarkTrolleyFailed target="{target}"/>
        <!-- A held trolley was put down at the bumper: room to plan from. -->
        <ForceSuccess><BackUp distance="1.0"/></ForceSuccess>
      </Sequence>
    </Fallback>
  </BehaviorTree>
</root>
