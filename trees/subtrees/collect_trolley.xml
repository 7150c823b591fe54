<?xml version="1.0"?>
<!-- Approach, grasp, return to the dock and release one trolley. A failed
     approach or grasp backs up and retries (three attempts in all); a
     failed return backs up, waits and re-plans (three more tries). A trolley
     that slips out of the gripper on the way (IsHolding turns false: the
     executive put it down where it fell, a seen trolley again) ends the
     cycle, and the next selection goes back for it, up to three slips. When
     all that fails the trolley is marked failed with its reason (and dropped
     if held), and the mission moves on. -->
<root BTCPP_format="4">
  <BehaviorTree ID="CollectTrolley">
    <Fallback>
      <Sequence name="collect">
        <RetryUntilSuccessful num_attempts="3">
          <Fallback>
            <Sequence name="take">
              <ApproachTrolley target="{target}"/>
              <Grasp target="{target}"/>
            </Sequence>
            <ForceFailure><BackUp distance="1.0"/></ForceFailure>
          </Fallback>
        </RetryUntilSuccessful>
        <ReactiveSequence name="carry">
          <IsHolding/>
          <RecoveryNode number_of_retries="3">
            <ReturnToDock/>
            <Sequence name="clear_and_wait">
              <ForceSuccess><BackUp distance="0.5"/></ForceSuccess>
              <Sleep msec="1000"/>
            </Sequence>
          </RecoveryNode>
        </ReactiveSequence>
        <Release/>
        <ForceSuccess><BackUp distance="1.0"/></ForceSuccess>
      </Sequence>
      <TrolleySlipped target="{target}" max_slips="3"/>
      <MarkTrolleyFailed target="{target}"/>
    </Fallback>
  </BehaviorTree>
</root>
