// Replaced by the runtime core (rig, influence tables, deformer).
namespace myoface {}
