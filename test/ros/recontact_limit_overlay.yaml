# system_push_recontact_limit.test: one re-approach allowed, so the second lost contact ends the goal.
max_recontacts: 1
