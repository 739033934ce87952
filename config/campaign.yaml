# The controller overlay of the ROS-level campaign episodes (test/ros/system_push_campaign.test,
# scripts/ros_campaign.sh), loaded after config/controller.yaml: the robot starts anywhere, facing
# any way, so a goal with the box out of view turns it in place until the tracker has the box, at
# the core campaign's rate (campaign/campaign.h, CampaignParams::search_turn_rate).
search_turn_rate: 0.2
