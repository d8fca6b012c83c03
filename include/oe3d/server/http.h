// `oe3d serve`'s HTTP side: cpp-httplib (Debian's libcpp-httplib-dev) in front of server::Api.
// It serves the page (web/: index.html, app.js, style.css), three.js from Debian's libjs-three
// (three.min.js and OrbitControls.js of /usr/share/javascript/three), and hands every /api/
// request to Api::Handle. Nothing is fetched from anywhere else.
//
// Safety on top of Api's: it listens on 127.0.0.1 unless told otherwise; a request body larger
// than the limits (Limits::max_upload_bytes for an upload, max_body_bytes otherwise) is refused
// with 413 before it is read; a POST must say what it sends (Content-Type application/json, or
// application/octet-stream for an upload; else 415), which a page of another site cannot do
// without the browser asking first (a CORS preflight this server never grants); and, listening
// on a loopback address, a request whose Host header is not a loopback name is refused (403), so
// a page whose name is made to point at 127.0.0.1 (DNS rebinding) cannot reach the API.
//
// Threading: Run blocks on the calling thread and answers requests on a pool of worker threads;
// Stop may be called from any thread (or a signal handler's helper thread).
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "oe3d/server/api.h"

namespace oe3d::server {

struct HttpParams {
    std::string host = "127.0.0.1";
    int port = 8080;            // 0 = any free port (Bind returns it)
    std::filesystem::path web;  // the page's folder (index.html, app.js, style.css)
    std::filesystem::path three = "/usr/share/javascript/three";  // libjs-three
    int workers = 8;                                              // request threads
};

class HttpServer {
  public:
    // `api` must outlive the server. InvalidArgument for a bad port or worker count; IoError
    // when web/index.html is missing.
    HttpServer(Api& api, HttpParams params);
    ~HttpServer();
    HttpServer(const HttpServer&) = delete;
    HttpServer& operator=(const HttpServer&) = delete;

    // Binds the socket and returns the port; IoError when the address cannot be bound.
    int Bind();
    // Answers requests until Stop (Bind first).
    void Run();
    void Stop();

  private:
    struct State;
    std::unique_ptr<State> state_;
};

}  // namespace oe3d::server
