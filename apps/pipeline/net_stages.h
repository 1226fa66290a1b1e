// Stages 3 and 4 of `codedvo bench` (issue 13): training the CodedVO paper's three depth nets
// (Shah et al., RA-L 2024, Tables I and II) on the training sequences, and predicting metric
// depth on every test sequence with each. Both call the depth net's library API
// (evaluator/depthnet/training_run.h, prediction.h) through the libtorch module.
//   nets/<net>/                          the training run (config.json, log.csv, last.pt, best.pt);
//   sequences/<test>/pred_depth_<net>/   its depth maps (EXR metres, PNG x 5000).
// There is no validation set: the test sequences are what the tables score, so best.pt is the
// last epoch's net. A killed training resumes from last.pt (the same epochs, the same bytes).
#pragma once

#include <string>
#include <vector>

#include "apps/pipeline/pipeline.h"

namespace codedvo::depthnet {
class DepthNetModule;
}

namespace codedvo::apps {

// One of the paper's nets.
struct NetPlan {
  std::string name;      // Folder and pred_depth_ name: aif_ldw, coded_l1, coded_ldw.
  std::string label;     // Row label in the tables (Markdown, CSV).
  std::string tex;       // The same in LaTeX.
  bool coded = true;     // Coded images in (else the all-in-focus rgb/).
  bool weighted = true;  // L_dw, w = 2^(-0.3 d) (else L1).
};

// AiF + L_dw (the paper's "AiF" row), coded + L1, coded + L_dw, in that order.
const std::vector<NetPlan>& PaperNets();

// Trains net on the training sequences' images (coded ones from coded_folder) into nets/<name>/.
// upstream_key: the key of the stages whose outputs it reads. Throws codedvo::Error naming the
// stage and the file at fault.
StageResult TrainStage(const PipelineRun& run, const NetPlan& net,
                       const std::vector<SequencePlan>& train, const std::string& coded_folder,
                       const std::string& upstream_key, const depthnet::DepthNetModule& module,
                       const StageCache& cache);

// Predicts depth for every frame of test with net's best.pt, into its pred_depth_<name>/.
StageResult PredictStage(const PipelineRun& run, const NetPlan& net, const SequencePlan& test,
                         const std::string& coded_folder, const std::string& upstream_key,
                         const depthnet::DepthNetModule& module, const StageCache& cache);

}  // namespace codedvo::apps
