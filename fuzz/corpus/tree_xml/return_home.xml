<?xml version="1.0"?>
<!-- The operator's "return home" (trolleybot_node's ~return_home service,
     docs/ros.md): the mission's tree is halted and this one runs instead.
     Drive to the dock (a failed try backs up, waits and re-plans, three
     more tries), put down a held trolley there, back off. The mission ends
     as returned_home when it succeeds. Empty-handed it drives to within
     1 m of the dock pose (ReturnToDock is for a held trolley). -->
<root BTCPP_format="4" main_tree_to_execute="ReturnHome">
  <BehaviorTree ID="ReturnHome">
    <Sequence name="home">
      <RecoveryNode number_of_retries="3">
        <Fallback name="to_the_dock">
          <Sequence>
            <IsHolding/>
            <ReturnToDock/>
          </Sequence>
          <Sequence>
            <Inverter><IsHolding/></Inverter>
            <NavigateToPose goal="{dock}" radius="1.0"/>
          </Sequence>
        </Fallback>
        <Sequence name="clear_and_wait">
          <ForceSuccess><BackUp distance="0.5"/></ForceSuccess>
          <Sleep msec="1000"/>
        </Sequence>
      </RecoveryNode>
      <Fallback name="put_down">
        <Inverter><IsHolding/></Inverter>
        <Sequence>
          <Release/>
          <ForceSuccess><BackUp distance="1.0"/></ForceSuccess>
        </Sequence>
      </Fallback>
    </Sequence>
  </BehaviorTree>
</root>
