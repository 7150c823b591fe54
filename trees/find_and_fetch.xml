<?xml version="1.0"?>
<!-- The default mission (paper Sec. IV, V-C): explore an unknown building,
     inspect proposals, collect every trolley to the dock, resume exploring,
     until no frontier, proposal or confirmed trolley is left.
     Every cycle re-selects the next target through the TSP-PC (an
     interrupted goal is not remembered: it is selected again if it is still
     the best). A trolley that comes into view interrupts exploring and
     inspecting at once. Node reference: docs/trees.md. -->
<root BTCPP_format="4" main_tree_to_execute="FindAndFetch">
  <include path="subtrees/collect_trolley.xml"/>
  <include path="subtrees/explore_target.xml"/>

  <BehaviorTree ID="FindAndFetch">
    <Sequence name="mission">
      <ForceSuccess>
        <KeepRunningUntilFailure name="cycles">
          <Sequence name="cycle">
            <SelectNextTarget target="{target}" target_kind="{target_kind}"/>
            <ForceSuccess>
              <Fallback name="by_kind">
                <Sequence>
                  <IsTargetKind target_kind="{target_kind}" kind="trolley"/>
                  <SubTree ID="CollectTrolley" target="{target}"/>
                </Sequence>
                <Sequence>
                  <IsTargetKind target_kind="{target_kind}" kind="proposal"/>
                  <ReactiveSequence>
                    <Inverter><TrolleyInView/></Inverter>
                    <InspectProposal target="{target}"/>
                  </ReactiveSequence>
                </Sequence>
                <Sequence>
                  <IsTargetKind target_kind="{target_kind}" kind="frontier"/>
                  <SubTree ID="ExploreTarget" target="{target}"/>
                </Sequence>
              </Fallback>
            </ForceSuccess>
          </Sequence>
        </KeepRunningUntilFailure>
      </ForceSuccess>
      <ExplorationComplete/>
    </Sequence>
  </BehaviorTree>
</root>
