<?xml version="1.0"?>
<!-- Exploration only (the paper's Sec. V-B setting): frontiers are explored
     in the TSP-PC's order (groups T2-T4); proposals and trolleys are not
     selected. The mission ends when no frontier is left. -->
<root BTCPP_format="4" main_tree_to_execute="ExploreOnly">
  <BehaviorTree ID="ExploreOnly">
    <ForceSuccess>
      <KeepRunningUntilFailure>
        <Sequence>
          <SelectNextTarget kinds="frontier" target="{target}" target_kind="{target_kind}"/>
          <ForceSuccess>
            <NavigateTo target="{target}"/>
          </ForceSuccess>
        </Sequence>
      </KeepRunningUntilFailure>
    </ForceSuccess>
  </BehaviorTree>
</root>
