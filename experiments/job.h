// One job of a planned experiment, run in the current process: open the
// frame, match, score by the prediction error (and ground truth where it
// exists), and write the job's record atomically (after its disparity map and
// example images), so a record on disk always describes finished work.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "io/triplet.h"

namespace thirdeye::experiments {

// The source a frame locator names (Middlebury, triplet directory, ...), for
// checking at plan time that it opens.
std::unique_ptr<TripletSource> OpenLocatorSource(const nlohmann::json& locator);

// The frame of a job of DIR/plan.json (rendered frames come from DIR/frames/).
TripletFrame LoadJobFrame(const std::string& out_dir, const nlohmann::json& job);

// Runs the job and writes its record; returns the record. An InputError or
// out-of-memory inside the job becomes a record with status "failed".
//
// For testing the runner's isolation, THIRDEYE_FAULT_INJECT="crash:GLOB",
// "hang:GLOB" or "oom:GLOB" makes jobs whose id matches GLOB crash (SIGSEGV),
// never finish, or allocate without bound.
nlohmann::json RunJob(const std::string& out_dir, const nlohmann::json& plan,
                      const nlohmann::json& job);

// The record of a job that did not finish by itself (crash, time limit, ...).
nlohmann::json FailedRecord(const nlohmann::json& job, const std::string& reason);
void WriteRecord(const std::string& out_dir, const nlohmann::json& job,
                 const nlohmann::json& record);
// The job's record if it exists and belongs to this job's key; null otherwise.
nlohmann::json ReadCurrentRecord(const std::string& out_dir, const nlohmann::json& job);

// The job of `plan` with this id; throws InputError naming it when absent.
const nlohmann::json& FindJob(const nlohmann::json& plan, const std::string& id);

}  // namespace thirdeye::experiments
