<?xml version="1.0"?>
<!-- Approach, grasp, return to the dock and release one trolley. A failed
     approach or grasp backs up and retries (three attempts in all); a
     failed return backs up, waits and re-plans (three more tries). When all
     that fails the trolley is marked failed with its reason (and dropped if
     held), and the mission moves on. -->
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
        <RecoveryNode number_of_retries="3">
          <ReturnToDock/>
          <Sequence name="clear_and_wait">
            <ForceSuccess><BackUp distance="0.5"/></ForceSuccess>
            <Sleep msec="1000"/>
          </Sequence>
        </RecoveryNode>
        <Release/>
        <ForceSuccess><BackUp distance="1.0"/></ForceSuccess>
      </Sequence>
      <MarkTrolleyFailed target="{target}"/>
    </Fallback>
  </BehaviorTree>
</root>
