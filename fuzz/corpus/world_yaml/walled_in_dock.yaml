# A room whose dock is walled in: the robot can take the trolley but never
# bring it home, so every return fails. docs/trees.md's edit 1 (a more
# patient return) on it; the same room as the test
# TreeEdits.APatientReturnTriesFiveTimesAndWaitsLonger.
name: walled_in_dock
ceiling: {height: 3.0}
walls:
  - {from: [0, 0], to: [12, 0], thickness: 0.2}
  - {from: [12, 0], to: [12, 6], thickness: 0.2}
  - {from: [12, 6], to: [0, 6], thickness: 0.2}
  - {from: [0, 6], to: [0, 0], thickness: 0.2}
  - {from: [0, 3.6], to: [3, 3.6], thickness: 0.2}
  - {from: [3, 3.6], to: [3, 6], thickness: 0.2}
trolleys:
  - {pose: [8.0, 3.0, 0.0]}
dock: {pose: [1.6, 4.8, 3.14159], radius: 0.8}
start: [5.0, 3.0, 0.0]
