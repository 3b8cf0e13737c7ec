// The communicator of a process that runs alone (communicator.h): rank 0 of 1.
#pragma once

#include "vapr/parallel/communicator.h"

namespace vapr::parallel {

class SingleProcess final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  int host_rank() const override { return 0; }
  void send(int to, int tag, const std::string& data) override;
  Message receive(int from, int tag) override;
  std::vector<std::string> all_gather(const std::string& data) override;
};

}  // namespace vapr::parallel
