# The paper's Fig. 9 situation: a trolley behind the robot at the start, out
# of the front camera's view. The LiDAR proposes it (an object proposal);
# the camera confirms it only when the robot inspects the proposal.
# Used by docs/trees.md's edit 4 and by the test
# Mission.TrolleyOutOfTheCamerasViewIsFoundThroughItsProposal (the same room).
name: fig9_room
ceiling: {height: 3.0}
walls:
  - {from: [0, 0], to: [10, 0], thickness: 0.2}
  - {from: [10, 0], to: [10, 6], thickness: 0.2}
  - {from: [10, 6], to: [0, 6], thickness: 0.2}
  - {from: [0, 6], to: [0, 0], thickness: 0.2}
trolleys:
  - {pose: [2.8, 3.0, 3.14159]}
dock: {pose: [1.6, 4.8, 3.14159], radius: 0.8}
start: [5.0, 3.0, 0.0]
