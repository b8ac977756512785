// RestApi: the routes of /api/v1 (proto/openapi.yaml is their contract): health, the scene
// catalog and the data directory, and bake jobs (submit, list, get, cancel, download). A pure
// function of an HttpRequest over the catalog and the job store, apart from libwebsockets: the
// server runs it on its REST worker threads, because a request may load a scene or wait for
// SQLite, and the event loop must not. Every error is a problem+json naming the field.
#pragma once

#include <chrono>
#include <functional>
#include <optional>

#include "api/Http.h"
#include "api/JsonBodies.h"
#include "catalog/SceneCatalog.h"
#include "jobs/JobStore.h"

namespace vicinity::api {

class RestApi {
 public:
  static constexpr std::size_t kMaxBodyBytes = 64 * 1024;

  // `job_submitted` is called after a new job was queued (the runner's wake()); any thread.
  RestApi(SceneCatalog& scenes, JobStore& jobs, std::function<void()> job_submitted);

  // Any thread, concurrently. Never throws: anything unexpected is a 500 problem.
  HttpResponse handle(const HttpRequest& request) const;

 private:
  HttpResponse route(const HttpRequest& request) const;
  HttpResponse health() const;
  HttpResponse scenes_list() const;
  HttpResponse scene_get(const std::string& id) const;
  HttpResponse scene_steps(const std::string& id) const;
  HttpResponse scene_load(const HttpRequest& request) const;
  HttpResponse data_list() const;
  HttpResponse bakes_list(const HttpRequest& request) const;
  HttpResponse bake_submit(const HttpRequest& request) const;
  HttpResponse bake_steps(const BakeRequestBody& body) const;  // one job per step of a range
  std::optional<HttpResponse> crop_problem(const CatalogScene& scene, const Crop& crop) const;
  JobStore::Submitted submit(const std::string& scene, std::uint64_t hash, const BakeRequestBody& body) const;
  HttpResponse bake_get(const std::string& id) const;
  HttpResponse bake_cancel(const std::string& id) const;
  HttpResponse bake_result(const std::string& id) const;

  SceneCatalog& scenes_;
  JobStore& jobs_;
  std::function<void()> job_submitted_;
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
};

}  // namespace vicinity::api
