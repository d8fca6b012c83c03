#include "oe3d/server/http.h"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

#include "oe3d/core/error.h"

namespace oe3d::server {
namespace {

namespace fs = std::filesystem;

void JsonError(httplib::Response& res, int status, const std::string& message) {
    res.status = status;
    res.set_content(nlohmann::json{{"error", message}}.dump(), "application/json");
}

std::string Lower(std::string text) {
    std::transform(text.begin(), text.end(), text.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return text;
}

bool IsLoopbackHost(const std::string& host) {
    return host == "127.0.0.1" || host == "localhost" || host == "::1" || host == "[::1]";
}

// The Host header without its port.
std::string HostName(const std::string& header) {
    if (!header.empty() && header.front() == '[') {
        const auto end = header.find(']');
        return end == std::string::npos ? header : header.substr(0, end + 1);
    }
    return Lower(header.substr(0, header.find(':')));
}

bool ReadFile(const fs::path& path, std::string& out) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    std::ostringstream buffer;
    buffer << in.rdbuf();
    out = buffer.str();
    return true;
}

}  // namespace

struct HttpServer::State {
    Api* api = nullptr;
    HttpParams params;
    httplib::Server server;
    bool loopback = true;

    void Static(const std::string& route, fs::path file, const std::string& type) {
        server.Get(route,
                   [file = std::move(file), type](const httplib::Request&, httplib::Response& res) {
                       std::string body;
                       if (!ReadFile(file, body)) {
                           JsonError(res, 404, file.string() + ": not found on the server");
                           return;
                       }
                       res.set_header("Cache-Control", "no-cache");
                       res.set_content(body, type);
                   });
    }

    void ToApi(const httplib::Request& req, httplib::Response& res) {
        Request request;
        request.method = req.method;
        request.path = req.path;
        for (const auto& [key, value] : req.params) request.query.emplace(key, value);
        if (req.method == "POST") {
            const std::string type = Lower(req.get_header_value("Content-Type"));
            const bool upload = req.path == "/api/scenes";
            const std::string wanted = upload ? "application/octet-stream" : "application/json";
            if (type.compare(0, wanted.size(), wanted) != 0) {
                JsonError(res, 415, "POST " + req.path + ": send Content-Type: " + wanted);
                return;
            }
        }
        request.body = req.body;
        const Response response = api->Handle(request);
        res.status = response.status;
        res.set_header("Cache-Control", "no-store");
        if (response.status == 503) res.set_header("Retry-After", "1");
        res.set_content(response.body, response.content_type);
    }
};

HttpServer::HttpServer(Api& api, HttpParams params) : state_(std::make_unique<State>()) {
    if (params.port < 0 || params.port > 65535) {
        throw InvalidArgument("port " + std::to_string(params.port) + ": must be in 0..65535");
    }
    if (params.workers < 1 || params.workers > 256) {
        throw InvalidArgument("workers: must be in 1..256");
    }
    if (!fs::is_regular_file(params.web / "index.html")) {
        throw IoError((params.web / "index.html").string() + ": the page is missing");
    }
    state_->api = &api;
    state_->params = std::move(params);
    State& s = *state_;
    s.loopback = IsLoopbackHost(s.params.host);
    const Limits limits = api.params().limits;
    const int workers = s.params.workers;
    s.server.new_task_queue = [workers] {
        return new httplib::ThreadPool(static_cast<std::size_t>(workers));
    };
    // The largest body anything takes; the pre-routing handler refuses larger ones by route.
    s.server.set_payload_max_length(std::max(limits.max_upload_bytes, limits.max_body_bytes));
    s.server.set_read_timeout(30, 0);
    s.server.set_write_timeout(30, 0);
    s.server.set_pre_routing_handler([&s, limits](const httplib::Request& req,
                                                  httplib::Response& res) {
        // No compression: cpp-httplib compresses text with brotli at quality 11, which took 26 s
        // for three.min.js (600 KB) on the loaded 2-core machine, and saves nothing on a local
        // connection. (The request object is not const: httplib hands it over as const only.)
        const_cast<httplib::Request&>(req).headers.erase("Accept-Encoding");
        if (s.loopback && !IsLoopbackHost(HostName(req.get_header_value("Host")))) {
            JsonError(res, 403,
                      "Host " + req.get_header_value("Host").substr(0, 100) +
                          ": this server answers only to 127.0.0.1 and localhost");
            return httplib::Server::HandlerResponse::Handled;
        }
        if (req.has_header("Content-Length")) {
            const std::string text = req.get_header_value("Content-Length");
            const bool upload = req.path == "/api/scenes";
            const std::size_t limit = upload ? limits.max_upload_bytes : limits.max_body_bytes;
            std::size_t length = 0;
            bool ok = !text.empty() && text.size() < 20;
            for (char c : text) {
                if (!std::isdigit(static_cast<unsigned char>(c))) ok = false;
            }
            if (ok) length = std::stoull(text);
            if (!ok || length > limit) {
                JsonError(res, 413,
                          "request body of " + text.substr(0, 20) +
                              " bytes: more than the limit of " + std::to_string(limit) + " bytes");
                res.set_header("Connection", "close");
                return httplib::Server::HandlerResponse::Handled;
            }
        }
        return httplib::Server::HandlerResponse::Unhandled;
    });
    s.server.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
        if (res.body.empty()) {
            JsonError(res, res.status,
                      res.status == 413 ? "request body: more than the limit"
                                        : "HTTP " + std::to_string(res.status) + " for " +
                                              req.path.substr(0, 200));
        }
    });
    s.server.set_exception_handler(
        [](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
            JsonError(res, 500, "internal error");
        });
    const fs::path web = s.params.web;
    s.Static("/", web / "index.html", "text/html; charset=utf-8");
    s.Static("/index.html", web / "index.html", "text/html; charset=utf-8");
    s.Static("/app.js", web / "app.js", "text/javascript; charset=utf-8");
    s.Static("/style.css", web / "style.css", "text/css; charset=utf-8");
    s.Static("/three/three.min.js", s.params.three / "build" / "three.min.js",
             "text/javascript; charset=utf-8");
    s.Static("/three/OrbitControls.js",
             s.params.three / "examples" / "js" / "controls" / "OrbitControls.js",
             "text/javascript; charset=utf-8");
    const auto api_handler = [&s](const httplib::Request& req, httplib::Response& res) {
        s.ToApi(req, res);
    };
    s.server.Get(R"(/api/.*)", api_handler);
    s.server.Post(R"(/api/.*)", api_handler);
    s.server.Put(R"(/api/.*)", api_handler);
    s.server.Delete(R"(/api/.*)", api_handler);
    s.server.Patch(R"(/api/.*)", api_handler);
}

HttpServer::~HttpServer() { Stop(); }

int HttpServer::Bind() {
    State& s = *state_;
    int port = 0;
    if (s.params.port == 0) {
        port = s.server.bind_to_any_port(s.params.host);
    } else {
        port = s.server.bind_to_port(s.params.host, s.params.port) ? s.params.port : -1;
    }
    if (port <= 0) {
        throw IoError(s.params.host + ":" + std::to_string(s.params.port) +
                      ": cannot listen (address in use or not this machine's)");
    }
    return port;
}

void HttpServer::Run() { state_->server.listen_after_bind(); }

void HttpServer::Stop() {
    if (state_) state_->server.stop();
}

}  // namespace oe3d::server
