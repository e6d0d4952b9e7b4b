// The one place that maps integrator names to implementations.
#include <algorithm>
#include <stdexcept>

#include "sim/integrators/integrator.h"
#include "sim/integrators/euler.h"
#include "sim/integrators/implicit.h"
#include "sim/integrators/leapfrog.h"
#include "sim/integrators/merson.h"
#include "sim/integrators/rk4.h"

namespace drape {

void compute_accelerations(const ClothModel& model, const ForceSet& forces, const Matrix3X& x,
                           const Matrix3X& v, Workspace& ws) {
  forces.compute(model, x, v, ws.force_N);
  ws.accel_m_s2.noalias() = ws.force_N * model.inv_mass_per_kg.asDiagonal();
  if (!ws.welds.empty()) ws.welds.share(model.mass_kg, ws.force_N, ws.accel_m_s2);
}

std::vector<std::string> integrator_names() {
  return {"leapfrog", "explicit_euler", "symplectic_euler", "rk4", "merson", "implicit_euler",
          "implicit_midpoint", "bdf2", "merson_stiff"};
}

bool implicit_method(const std::string& name) {
  const std::vector<std::string> names = integrator_names();
  if (std::find(names.begin(), names.end(), name) == names.end()) return false;
  return dynamic_cast<const LinearlyImplicit*>(make_integrator(name).get()) != nullptr;
}

std::unique_ptr<Integrator> make_integrator(const std::string& name, const IntegratorOptions& options) {
  if (name == "leapfrog") return std::make_unique<Leapfrog>();
  if (name == "explicit_euler") return std::make_unique<ExplicitEuler>();
  if (name == "symplectic_euler") return std::make_unique<SymplecticEuler>();
  if (name == "rk4") return std::make_unique<Rk4>();
  if (name == "merson") return std::make_unique<Merson>(options.tolerance_m);
  if (name == "implicit_euler") return std::make_unique<ImplicitEuler>(options);
  if (name == "implicit_midpoint") return std::make_unique<ImplicitMidpoint>(options);
  if (name == "merson_stiff") return std::make_unique<MersonStiff>(options.tolerance_m);
  if (name == "bdf2") return std::make_unique<Bdf2>(options);
  std::string known;
  for (const std::string& n : integrator_names()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown integrator '" + name + "' (known: " + known + ")");
}

}  // namespace drape
