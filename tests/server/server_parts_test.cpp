// The server's pure parts: token files, routing, request checks, percent-decoding, joint
// selectors, the SQLite store (a real database in a scratch directory), live metrics.

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "server/app.hpp"
#include "server/auth.hpp"
#include "server/http_session.hpp"
#include "server/router.hpp"
#include "server/session_manager.hpp"
#include "server/store.hpp"
#include "sim/engine/telemetry.hpp"

namespace hexapod::server {
namespace {

TEST(AuthTest, ParsesTokensAndAuthenticatesBearer) {
  const auto entries = ParseTokens(
      "# class 3B\nms_lee teacher abcdefghijklmnop1\n\nanna student ANNA_token-123456  # row 2\n",
      "tokens.txt");
  ASSERT_EQ(entries.size(), 2u);
  const Auth auth(entries);
  EXPECT_TRUE(auth.enabled());
  const auto anna = auth.Authenticate("Bearer ANNA_token-123456");
  ASSERT_TRUE(anna);
  EXPECT_EQ(anna->name, "anna");
  EXPECT_FALSE(anna->teacher());
  EXPECT_TRUE(auth.Authenticate("abcdefghijklmnop1")->teacher());
  EXPECT_FALSE(auth.Authenticate("Bearer ANNA_token-12345"));  // a prefix is not the token
  EXPECT_FALSE(auth.Authenticate(""));
  EXPECT_TRUE(auth.IsTeacher("ms_lee"));
  EXPECT_FALSE(auth.IsTeacher("anna"));
}

TEST(AuthTest, NoTokensMeansTheLocalTeacher) {
  const Auth open;
  EXPECT_FALSE(open.enabled());
  EXPECT_EQ(open.Authenticate("")->name, "local");
  EXPECT_TRUE(open.Authenticate("")->teacher());
}

TEST(AuthTest, RejectsMalformedTokenFiles) {
  const auto fails = [](const char* text, const char* needle) {
    try {
      ParseTokens(text, "t.txt");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what()).find(needle) != std::string::npos;
    }
    return false;
  };
  EXPECT_TRUE(fails("anna student short\n", "t.txt:1"));
  EXPECT_TRUE(fails("anna admin abcdefghijklmnop1\n", "role"));
  EXPECT_TRUE(
      fails("a student abcdefghijklmnop1\na student abcdefghijklmnop2\n", "duplicate name"));
  EXPECT_TRUE(
      fails("a student abcdefghijklmnop1\nb student abcdefghijklmnop1\n", "duplicate token"));
  EXPECT_TRUE(fails("a student abcdefghijklmno p1\n", "expected NAME ROLE TOKEN"));
  EXPECT_TRUE(fails("# nothing\n", "no tokens"));
}

TEST(RouterTest, MatchesCapturesAndReports404And405) {
  Router r;
  int hit = 0;
  r.Add(http::verb::get, "/api/sessions/{id}/joints/{selector}/gains",
        [&](const RequestContext&) -> Reply {
          hit = 1;
          return Response{};
        });
  r.Add(http::verb::put, "/api/sessions/{id}/joints/{selector}/gains",
        [&](const RequestContext&) -> Reply {
          hit = 2;
          return Response{};
        });
  std::vector<std::string> params;
  r.Match(http::verb::put, "/api/sessions/abc/joints/leg1.hip1/gains", params);
  EXPECT_EQ(params, (std::vector<std::string>{"abc", "leg1.hip1"}));
  try {
    r.Match(http::verb::post, "/api/sessions/abc/joints/leg1/gains", params);
    FAIL() << "expected 405";
  } catch (const ApiError& e) {
    EXPECT_EQ(e.status(), http::status::method_not_allowed);
    EXPECT_EQ(e.details()["allow"], nlohmann::json({"GET", "PUT"}));
  }
  for (const char* path :
       {"/api/sessions/abc/joints/gains", "/api/sessions//joints/x/gains",
        "/api/sessions/a%2Fb/joints/x/gains", "/api/sessions/abc/joints/x/gains/"}) {
    try {
      r.Match(http::verb::get, path, params);
      ADD_FAILURE() << path << " matched";
    } catch (const ApiError& e) {
      EXPECT_EQ(e.status(), http::status::not_found) << path;
    }
  }
}

// Every dashboard file, asked for from several threads at once (as a browser loading the page
// does), is found. (The path check once read views into a temporary already freed, and a file
// now and then got a 404 in the full suite; in a release build the freed bytes stay the same
// call after call, so this passes with that bug too: the sanitizer build is what sees it.)
TEST(ServeStaticTest, FindsEveryDashboardFileFromManyThreadsAtOnce) {
  App app;
  app.static_root = std::filesystem::canonical(HEXAPOD_SOURCE_DIR "/static");
  std::vector<std::string> paths;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(app.static_root)) {
    const std::string rel = std::filesystem::relative(entry.path(), app.static_root).string();
    if (entry.is_regular_file() && rel.front() != '.') paths.push_back("/" + rel);
  }
  ASSERT_GT(paths.size(), 10u);
  std::atomic<int> missing = 0;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      Request req;
      req.version(11);
      for (int round = 0; round < 50; ++round) {
        for (const std::string& path : paths) {
          try {
            const Reply reply = ServeStatic(app, req, path);
            if (!std::holds_alternative<FileResponse>(reply)) ++missing;
          } catch (const std::exception&) {
            ++missing;
          }
        }
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(missing, 0) << "of " << 4 * 50 * paths.size() << " requests";
}

TEST(HttpUtilTest, PercentDecodeAndQuery) {
  EXPECT_EQ(*PercentDecode("a%20b%2F"), "a b/");
  EXPECT_FALSE(PercentDecode("%2"));
  EXPECT_FALSE(PercentDecode("%zz"));
  EXPECT_FALSE(PercentDecode("a%00b"));
  EXPECT_EQ(*QueryParam("telemetry_hz=50&access_token=x%2By", "access_token"), "x+y");
  EXPECT_FALSE(QueryParam("telemetry_hz=50", "access_token"));
}

TEST(HttpSessionTest, CheckRequestRejectsWhatRfc9112Rejects) {
  Request ok{http::verb::get, "/", 11};
  ok.set(http::field::host, "a");
  EXPECT_EQ(CheckRequest(ok), "");
  Request no_host{http::verb::get, "/", 11};
  EXPECT_NE(CheckRequest(no_host), "");
  Request two_hosts = ok;
  two_hosts.insert(http::field::host, "b");
  EXPECT_NE(CheckRequest(two_hosts), "");
  Request gzip = ok;
  gzip.set(http::field::transfer_encoding, "gzip");
  EXPECT_NE(CheckRequest(gzip), "");
  Request chunked10{http::verb::post, "/", 10};
  chunked10.set(http::field::transfer_encoding, "chunked");
  EXPECT_NE(CheckRequest(chunked10), "");
  Request both = ok;
  both.set(http::field::transfer_encoding, "chunked");
  both.set(http::field::content_length, "3");
  EXPECT_NE(CheckRequest(both), "");
}

TEST(SelectJointsTest, NamesLegsKindsAndAll) {
  EXPECT_EQ(SelectJoints("leg1.hip1"), std::vector<int>{3});
  EXPECT_EQ(SelectJoints("leg2"), (std::vector<int>{6, 7, 8}));
  EXPECT_EQ(SelectJoints("leg2.*"), (std::vector<int>{6, 7, 8}));
  EXPECT_EQ(SelectJoints("knee"), (std::vector<int>{2, 5, 8, 11, 14, 17}));
  EXPECT_EQ(SelectJoints("all").size(), 18u);
  EXPECT_THROW(SelectJoints("leg6"), std::invalid_argument);
  EXPECT_THROW(SelectJoints("elbow"), std::invalid_argument);
}

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("hexapod-store-" + Store::NewId());
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(StoreTest, RowsSurviveReopening) {
  JobRow job;
  job.id = "j1";
  job.owner = "anna";
  job.kind = "sweep";
  job.spec_json = R"({"kind":"sweep"})";
  job.created_ms = 5;
  {
    Store store(dir_);
    store.PutSession({"s1", "anna", "walk", R"({"seed":3})", 7});
    store.InsertJob(job);
    job.state = "succeeded";
    job.progress = 1.0;
    job.result_json = R"({"x":1})";
    job.finished_ms = 9;
    store.UpdateJob(job);
    store.InsertModel({"m1", "anna", "hip", "leg1.hip1", 9, 16, "upload", "ab", 10, 8});
  }
  Store store(dir_);
  ASSERT_EQ(store.Sessions().size(), 1u);
  EXPECT_EQ(store.Sessions()[0].config_json, R"({"seed":3})");
  const auto j = store.Job("j1");
  ASSERT_TRUE(j);
  EXPECT_EQ(j->state, "succeeded");
  EXPECT_EQ(*j->result_json, R"({"x":1})");
  EXPECT_EQ(*j->finished_ms, 9);
  EXPECT_FALSE(j->started_ms);
  EXPECT_EQ(store.Model("m1")->clusters, 16);
  store.DeleteModel("m1");
  EXPECT_FALSE(store.Model("m1"));
  EXPECT_FALSE(store.Job("nope"));
}

TEST_F(StoreTest, RefusesAForeignDatabase) {
  std::filesystem::create_directories(dir_);
  {
    // Another program's SQLite file where hexapod.db should be.
    Store store(dir_);
  }
  std::filesystem::remove(dir_ / "hexapod.db");
  std::filesystem::remove(dir_ / "hexapod.db-wal");
  std::filesystem::remove(dir_ / "hexapod.db-shm");
  {
    std::ofstream junk(dir_ / "hexapod.db");
    junk << "this is not a database, just text long enough to have a header........";
  }
  EXPECT_THROW(Store{dir_}, std::runtime_error);
}

TEST(FormatTimeTest, Rfc3339Utc) {
  EXPECT_EQ(FormatTime(0), "1970-01-01T00:00:00.000Z");
  EXPECT_EQ(FormatTime(1'800'000'000'123), "2027-01-15T08:00:00.123Z");
}

TEST(LiveMeterTest, DistanceSpeedAndCycleOfTheDefaultWalk) {
  Scenario scenario;
  Simulation sim(scenario);
  LiveMeter meter(scenario, 5.0);
  MetricsAccumulator full(MetricsOptionsFor(scenario));
  while (sim.time_s() < 12.0 && sim.Step()) {
    meter.Add(sim);
    full.Add(sim.Sample());
  }
  const auto m = meter.metrics();
  const auto ref = full.Compute();
  EXPECT_NEAR(m.distance_m, ref.distance_m, 1e-9);
  EXPECT_NEAR(m.speed_m_per_min, ref.speed_m_per_min, 0.1 * ref.speed_m_per_min);
  EXPECT_NEAR(m.cycle_period_s, ref.cycle_period_s, 0.05 * ref.cycle_period_s);
  EXPECT_FALSE(m.fallen);
}

}  // namespace
}  // namespace hexapod::server
