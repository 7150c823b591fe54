<?xml version="1.0"?>
<!-- Edit 4 (docs/trees.md): the default mission without inspecting
     proposals — only frontiers and trolleys the camera confirms on the way
     are selected. A trolley the LiDAR proposes but the camera never faces
     (the paper's Fig. 9: behind the robot at the start) is never collected. -->
<root BTCPP_format="4" main_tree_to_execute="FindAndFetchNoInspection">
  <include path="../subtrees/collect_trolley.xml"/>
  <include path="../subtrees/explore_target.xml"/>

  <BehaviorTree ID="FindAndFetchNoInspection">
    <Sequence name="mission">
      <ReactiveSequence name="unless_stuck">
        <Inverter><IsStuck radius="0.3" duration="180"/></Inverter>
        <ForceSuccess>
          <KeepRunningUntilFailure name="cycles">
            <Sequence name="cycle">
              <SelectNextTarget kinds="frontier,trolley" target="{target}" target_kind="{target_kind}"/>
              <ForceSuccess>
                <Fallback name="by_kind">
                  <Sequence>
                    <IsTargetKind target_kind="{target_kind}" kind="trolley"/>
                    <SubTree ID="CollectTrolley" target="{target}"/>
                  </Sequence>
                  <SubTree ID="ExploreTarget" target="{target}"/>
                </Fallback>
              </ForceSuccess>
            </Sequence>
          </KeepRunningUntilFailure>
        </ForceSuccess>
      </ReactiveSequence>
      <ExplorationComplete/>
    </Sequence>
  </BehaviorTree>
</root>
