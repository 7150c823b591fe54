<?xml version="1.0"?>
<!-- Drive towards a frontier target until it is explored; a trolley in view
     ends it (the next cycle selects the trolley). A blocked path is
     re-planned by NavigateTo itself; when that fails, back up a little and
     try once more. -->
<root BTCPP_format="4">
  <BehaviorTree ID="ExploreTarget">
    <ReactiveSequence>
      <Inverter><TrolleyInView/></Inverter>
      <RecoveryNode number_of_retries="1">
        <NavigateTo target="{target}"/>
        <ForceSuccess><BackUp distance="0.5"/></ForceSuccess>
      </RecoveryNode>
    </ReactiveSequence>
  </BehaviorTree>
</root>
