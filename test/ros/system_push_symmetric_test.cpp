// system_push_symmetric.test: see system_push.h.
#include "system_push.h"

TEST(SystemPush, DeliversTheBox) { point_push::system_test::expectDelivered(1.2, 0.0, 0.0); }

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "system_push_symmetric_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
