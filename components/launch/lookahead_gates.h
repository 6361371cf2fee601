#pragma once
// Which peers a process must wait for in lockstep, and whether any peer
// needs its running progress reports.
//
// A process may run at most `dds.lookahead` steps ahead of a process that
// reads its topics, or the reader's cache (2 lookahead + 4 samples a topic)
// would lose samples it still needs. Most processes are held back by their
// inputs already: if a path of topics leads from a reader Q to a writer P
// with d delayed edges on it, P's step k needs Q's step k - d, so P can never
// be more than d steps ahead of Q. P waits for Q's progress reports only if
// no such path has d <= lookahead - in the paper's loop only the reference,
// which reads nothing. A process no peer waits for sends no running progress
// (each report is a datagram to every peer and a wake-up there: a good part
// of a lockstep step's datagrams). Edges into or out
// of a component that runs less often than every step (`every` > 1) count as
// no bound. The start, the end and failures are reported to every peer as
// before.

#include <map>
#include <set>
#include <string>
#include <vector>

#include "run/deployment_graph.h"
#include "deployment/deployment.h"

namespace sbw {

struct LookaheadGates {
  std::vector<std::string> wait_for;  // peers whose progress bounds this process's lead
  bool reports_progress = false;      // some peer waits for this process
};

// For every process on the network (not the after-run ones).
std::map<std::string, LookaheadGates> lookahead_gates(const Deployment& d, const DeploymentTopics& topics,
                                                      const std::set<std::string>& after_run);

}  // namespace sbw
