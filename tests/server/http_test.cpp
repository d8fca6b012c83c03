#include "oe3d/server/http.h"

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <string>
#include <thread>

#include "test_data.h"

namespace oe3d::server {
namespace {

namespace fs = std::filesystem;

fs::path WebFolder() {
    const char* source = std::getenv("OE3D_SOURCE_DIR");
    return fs::path(source ? source : ".") / "web";
}

// The HTTP side through a real socket on 127.0.0.1: the page, three.js, and the checks in front
// of the API.
class HttpTest : public ::testing::Test {
  protected:
    void SetUp() override {
        ServerParams params;
        params.memory = dir_ / "m.oe3d";
        params.create = learning::AgentParams{};
        params.limits.max_body_bytes = 1000;
        params.limits.max_upload_bytes = 5000;
        api_ = std::make_unique<Api>(params);
        HttpParams http;
        http.port = 0;
        http.web = WebFolder();
        server_ = std::make_unique<HttpServer>(*api_, http);
        port_ = server_->Bind();
        thread_ = std::thread([this] { server_->Run(); });
        client_ = std::make_unique<httplib::Client>("127.0.0.1", port_);
    }
    void TearDown() override {
        server_->Stop();
        thread_.join();
    }

    testing::TempDir dir_;
    std::unique_ptr<Api> api_;
    std::unique_ptr<HttpServer> server_;
    std::thread thread_;
    int port_ = 0;
    std::unique_ptr<httplib::Client> client_;
};

TEST_F(HttpTest, ServesThePageAndTheApi) {
    auto page = client_->Get("/");
    ASSERT_TRUE(page);
    EXPECT_EQ(page->status, 200);
    EXPECT_NE(page->body.find("app.js"), std::string::npos);
    EXPECT_EQ(client_->Get("/app.js")->status, 200);
    auto status = client_->Get("/api/status");
    ASSERT_TRUE(status);
    EXPECT_EQ(status->status, 200);
    EXPECT_EQ(nlohmann::json::parse(status->body)["exists"], false);
    if (fs::exists("/usr/share/javascript/three/build/three.min.js")) {
        EXPECT_EQ(client_->Get("/three/three.min.js")->status, 200);
        EXPECT_EQ(client_->Get("/three/OrbitControls.js")->status, 200);
    }
    EXPECT_EQ(client_->Get("/three/../../etc/passwd")->status, 404);
    EXPECT_EQ(client_->Get("/api/nothing")->status, 404);
}

TEST_F(HttpTest, RefusesWhatABrowserOfAnotherSiteOrAFloodWouldSend) {
    // No JSON content type: a cross-site form post cannot set one without a CORS preflight.
    auto plain = client_->Post("/api/forget", R"({"category": "a"})", "text/plain");
    ASSERT_TRUE(plain);
    EXPECT_EQ(plain->status, 415);
    auto json = client_->Post("/api/forget", R"({"category": "a"})", "application/json");
    EXPECT_EQ(json->status, 404);  // passed the checks; no such category
    // Over the limits: refused before the body is read.
    auto big = client_->Post("/api/forget", std::string(2000, ' '), "application/json");
    ASSERT_TRUE(big);
    EXPECT_EQ(big->status, 413);
    EXPECT_NE(big->body.find("limit"), std::string::npos);
    auto upload =
        client_->Post("/api/scenes?name=a.pcd", std::string(6000, 'x'), "application/octet-stream");
    ASSERT_TRUE(upload);
    EXPECT_EQ(upload->status, 413);
    auto bad_upload =
        client_->Post("/api/scenes?name=a.pcd", std::string(100, 'x'), "application/octet-stream");
    ASSERT_TRUE(bad_upload);
    EXPECT_EQ(bad_upload->status, 400);
    // DNS rebinding: a name that is not this machine's.
    httplib::Headers evil = {{"Host", "attacker.example:8080"}};
    auto rebound = client_->Get("/api/status", evil);
    ASSERT_TRUE(rebound);
    EXPECT_EQ(rebound->status, 403);
    // The server still answers.
    EXPECT_EQ(client_->Get("/api/status")->status, 200);
}

}  // namespace
}  // namespace oe3d::server
