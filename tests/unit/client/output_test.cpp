// What `ipp session show` and `ipp session list` print.
#include "output.h"

#include <gtest/gtest.h>

#include <string>

namespace ipp::client {
namespace {

ipp::v1::Session a_session() {
  ipp::v1::Session session;
  session.set_session_id("s-0123456789abcdef");
  session.set_vehicle_id("mav-1");
  session.set_frames_integrated(42);
  session.set_tree_size(7);
  return session;
}

TEST(SessionOutput, ShowsTheBudgetsUnderWayAndTheCallsWaitingOnlyWhileThereAreAny) {
  ipp::v1::Session session = a_session();
  const std::string idle = describe_session(session);
  EXPECT_NE(idle.find("frames   42, tree nodes 7\n"), std::string::npos) << idle;
  EXPECT_EQ(idle.find("under way"), std::string::npos) << idle;
  session.set_budgets_under_way(2);
  const std::string busy = describe_session(session);
  EXPECT_NE(busy.find("frames   42, tree nodes 7, 2 planning budget(s) under way\n"),
            std::string::npos)
      << busy;
  session.set_calls_waiting(3);
  const std::string crowded = describe_session(session);
  EXPECT_NE(crowded.find("frames   42, tree nodes 7, 2 planning budget(s) under way, 3 call(s) "
                         "waiting for the map\n"),
            std::string::npos)
      << crowded;
}

TEST(SessionOutput, JsonNamesEveryFieldAsTheContractDoes) {
  ipp::v1::Session session = a_session();
  session.set_budgets_under_way(1);
  const std::string json = to_json(session);
  EXPECT_NE(json.find("\"budgets_under_way\": 1"), std::string::npos) << json;
  EXPECT_NE(json.find("\"session_id\": \"s-0123456789abcdef\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"max_query_points\": 0"), std::string::npos) << "unset fields too";
}

TEST(SessionOutput, AnEmptyListSaysSo) {
  EXPECT_EQ(session_table({}), "no sessions\n");
}

}  // namespace
}  // namespace ipp::client
