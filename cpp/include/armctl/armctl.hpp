// armctl/armctl.hpp — everything in one include.
#pragma once

#include "armctl/backstepping_controller.hpp"
#include "armctl/controller.hpp"
#include "armctl/computed_torque_controller.hpp"
#include "armctl/disturbance.hpp"
#include "armctl/disturbance_observer.hpp"
#include "armctl/fv_controller.hpp"
#include "armctl/gain_bound.hpp"
#include "armctl/model.hpp"
#include "armctl/pd_controller.hpp"
#include "armctl/rbf_network.hpp"
#include "armctl/trajectory.hpp"
#include "armctl/safety.hpp"
#include "armctl/simulator.hpp"
#include "armctl/types.hpp"
#include "armctl/zero_controller.hpp"
