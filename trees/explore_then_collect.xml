<?xml version="1.0"?>
<!-- docs/trees.md's worked edit: explore the whole building first, then collect
     every confirmed trolley. Gives up when the robot has not moved 0.3 m for
     180 s (IsStuck), as the default tree does. -->
<root BTCPP_format="4" main_tree_to_execute="ExploreThenCollect">
  <include path="subtrees/collect_trolley.xml"/>
  <BehaviorTree ID="ExploreThenCollect">
    <Sequence>
      <ReactiveSequence>
        <Inverter><IsStuck radius="0.3" duration="180"/></Inverter>
        <Sequence>
          <!-- 1. explore: only frontiers and proposals are selected -->
          <ForceSuccess>
            <KeepRunningUntilFailure>
              <Sequence>
                <SelectNextTarget kinds="frontier,proposal" target="{target}" target_kind="{target_kind}"/>
                <ForceSuccess>
                  <Fallback>
                    <Sequence>
                      <IsTargetKind target_kind="{target_kind}" kind="proposal"/>
                      <!-- As in find_and_fetch.xml: a failed drive is retried once after
                           clearing and backing up (or waiting, boxed in). -->
                      <RecoveryNode number_of_retries="1">
                        <InspectProposal target="{target}"/>
                        <Sequence>
                          <ClearMapAround radius="3.0"/>
                          <Fallback>
                            <BackUp distance="0.5"/>
                            <DriveOnHeading distance="0.5"/>
                            <Sleep msec="2000"/>
                          </Fallback>
                        </Sequence>
                      </RecoveryNode>
                    </Sequence>
                    <NavigateTo target="{target}"/>
                  </Fallback>
                </ForceSuccess>
              </Sequence>
            </KeepRunningUntilFailure>
          </ForceSuccess>
          <!-- 2. collect every confirmed trolley, nearest first by the TSP-PC -->
          <ForceSuccess>
            <KeepRunningUntilFailure>
              <Sequence>
                <SelectNextTarget kinds="trolley" target="{target}" target_kind="{target_kind}"/>
                <ForceSuccess><SubTree ID="CollectTrolley" target="{target}"/></ForceSuccess>
              </Sequence>
            </KeepRunningUntilFailure>
          </ForceSuccess>
        </Sequence>
      </ReactiveSequence>
      <ExplorationComplete/>
    </Sequence>
  </BehaviorTree>
</root>
