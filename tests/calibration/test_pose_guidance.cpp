#include <gtest/gtest.h>
TEST(Placeholder, test_pose_guidance) { SUCCEED(); }
