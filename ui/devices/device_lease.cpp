#include "ui/devices/device_lease.h"

#include <map>
#include <utility>

namespace sp::ui {

namespace {

struct Holder {
  std::function<void()> release;
  std::function<void()> resume;
};

struct Leases {
  std::map<int, Holder> holders;
  int next_id = 1;
  int held = 0;
};

Leases& State() {
  static Leases leases;
  return leases;
}

}  // namespace

DeviceLease::DeviceLease() {
  Leases& s = State();
  if (s.held++ > 0) return;
  // Copies: a holder may remove itself while it releases.
  const std::map<int, Holder> holders = s.holders;
  for (const auto& [id, h] : holders)
    if (h.release) h.release();
}

DeviceLease::~DeviceLease() {
  Leases& s = State();
  if (--s.held > 0) return;
  const std::map<int, Holder> holders = s.holders;
  for (const auto& [id, h] : holders)
    if (h.resume) h.resume();
}

int DeviceLease::AddHolder(std::function<void()> release, std::function<void()> resume) {
  Leases& s = State();
  const int id = s.next_id++;
  s.holders[id] = Holder{std::move(release), std::move(resume)};
  return id;
}

void DeviceLease::RemoveHolder(int id) { State().holders.erase(id); }

int DeviceLease::held() { return State().held; }

}  // namespace sp::ui
