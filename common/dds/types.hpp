// Binds the fastddsgen-generated types (idl/) to the participant templates.
#pragma once

#include "Detection.h"
#include "DetectionPubSubTypes.h"
#include "FaultCommand.h"
#include "FaultCommandPubSubTypes.h"
#include "FaultStatus.h"
#include "FaultStatusPubSubTypes.h"
#include "GainCommand.h"
#include "GainCommandPubSubTypes.h"
#include "GroundTruth.h"
#include "GroundTruthPubSubTypes.h"
#include "Imu.h"
#include "ImuPubSubTypes.h"
#include "Lockstep.h"
#include "LockstepPubSubTypes.h"
#include "Mission.h"
#include "MissionPubSubTypes.h"
#include "MotorCommand.h"
#include "MotorCommandPubSubTypes.h"
#include "VehicleEvent.h"
#include "VehicleEventPubSubTypes.h"
#include "VehicleState.h"
#include "VehicleStatePubSubTypes.h"
#include "Record.h"
#include "RecordPubSubTypes.h"
#include "Scenario.h"
#include "ScenarioPubSubTypes.h"
#include "dds/participant.hpp"

namespace rotorguard::dds {

#define ROTORGUARD_TYPE(T) \
  template <>              \
  struct TypeTraits<::rotorguard::T> { using PubSub = ::rotorguard::T##PubSubType; }
ROTORGUARD_TYPE(ImuSample);
ROTORGUARD_TYPE(ImuBatch);
ROTORGUARD_TYPE(VehicleState);
ROTORGUARD_TYPE(MotorCommand);
ROTORGUARD_TYPE(Mission);
ROTORGUARD_TYPE(Setpoint);
ROTORGUARD_TYPE(VehicleEvent);
ROTORGUARD_TYPE(StateBatch);
ROTORGUARD_TYPE(GroundTruth);
ROTORGUARD_TYPE(FaultCommand);
ROTORGUARD_TYPE(GainCommand);
ROTORGUARD_TYPE(CommandBatch);
ROTORGUARD_TYPE(RecordBatch);
ROTORGUARD_TYPE(FlightInfo);
ROTORGUARD_TYPE(WindCommand);
ROTORGUARD_TYPE(ScenarioManifest);
ROTORGUARD_TYPE(Detection);
ROTORGUARD_TYPE(InferenceHealth);
ROTORGUARD_TYPE(FaultStatus);
#undef ROTORGUARD_TYPE

}  // namespace rotorguard::dds
