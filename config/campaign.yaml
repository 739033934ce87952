# The controller overlay for starting anywhere (the ROS-level campaign episodes,
# test/ros/campaign_episode.test and scripts/ros_campaign.sh; system_push_front.test), loaded
# after config/controller.yaml, as the core campaign runs the supervisor:
# - the robot starts facing any way, so a goal with the box out of view turns it in place until
#   the tracker has the box (campaign/campaign.h, CampaignParams::search_turn_rate);
# - the approach round the box loses it from the laser's view: the robot goes on with its last
#   pose for up to 30 s (the core's SupervisorParams default) and waits at the pre-contact pose
#   for the tracker. Only where nothing but the box can move.
search_turn_rate: 0.2
approach_blind_timeout: 30.0
