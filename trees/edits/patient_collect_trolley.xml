<?xml version="1.0"?>
<!-- Edit 1 (docs/trees.md): subtrees/collect_trolley.xml with a more patient
     return — nine tries (Nav2's rule: number_of_retries = tries - 1 = 8), each
     after a back-up and an 8 s wait, before the trolley is given up. -->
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
          <RecoveryNode number_of_retries="8">
            <ReturnToDock/>
            <Sequence name="clear_and_wait">
              <ForceSuccess><BackUp distance="0.5"/></ForceSuccess>
              <Sleep msec="8000"/>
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
