<?xml version="1.0"?>
<!-- Exploration only (the paper's Sec. V-B setting): frontiers are explored
     in the TSP-PC's order (groups T2-T4); proposals and trolleys are not
     selected. The mission ends when no frontier is left (or gives up when
     the robot has not moved 0.3 m for 180 s). -->
<root BTCPP_format="4" main_tree_to_execute="ExploreOnly">
  <BehaviorTree ID="ExploreOnly">
    <ReactiveSequence>
      <Inverter><IsStuck radius="0.3" duration="180"/></Inverter>
      <ForceSuccess>
        <KeepRunningUntilFailure>
          <Sequence>
            <SelectNextTarget kinds="frontier" target="{target}" target_kind="{target_kind}"/>
            <!-- A frontier that could not be reached is given up by NavigateTo; the next selection moves on. -->
            <ForceSuccess>
              <NavigateTo target="{target}"/>
            </ForceSuccess>
          </Sequence>
        </KeepRunningUntilFailure>
      </ForceSuccess>
    </ReactiveSequence>
  </BehaviorTree>
</root>
