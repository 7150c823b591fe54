<?xml version="1.0"?>
<!-- Drive towards a frontier target until it is explored; a trolley in view
     ends it (the next cycle selects the trolley). A blocked path is
     re-planned by NavigateTo itself; when that fails, forget what the map
     holds nearby that the newest scan sees through (someone who stood in
     the way), back up a little (or drive on, when there is no room
     behind; or wait, when there is none either way) and try once more. -->
<root BTCPP_format="4">
  <BehaviorTree ID="ExploreTarget">
    <ReactiveSequence>
      <Inverter><TrolleyInView/></Inverter>
      <RecoveryNode number_of_retries="1">
        <NavigateTo target="{target}"/>
        <Sequence name="clear_and_back_up">
          <ClearMapAround radius="3.0"/>
          <!-- Backwards, or forwards when the robot stands with its
               back to a door jamb (office seed 10, stop 51); boxed in
               (someone close behind, a wall ahead), wait for them to go:
               trying again at once failed 55 times in 16 s on office
               seed 6 (stop 54). -->
          <Fallback>
            <BackUp distance="0.5"/>
            <DriveOnHeading distance="0.5"/>
            <Sleep msec="2000"/>
          </Fallback>
        </Sequence>
      </RecoveryNode>
    </ReactiveSequence>
  </BehaviorTree>
</root>
