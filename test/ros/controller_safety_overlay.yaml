# controller_safety.test: the thesis's controller as issue 7's safety contract states it. A lost
# contact stops the robot (no re-approach: system_push_knocked.test covers that), and the box is
# pushed on the face the tracker reports with the goal as given (no face choice: a goal heading
# outside the table's domain is refused as outside it).
max_recontacts: 0
choose_face: false
