""" Contains all the data models used in inputs/outputs """

from .action_explanation import ActionExplanation
from .action_spec import ActionSpec
from .action_words import ActionWords
from .agent_create import AgentCreate
from .agent_create_default_method import AgentCreateDefaultMethod
from .agent_public import AgentPublic
from .agent_public_aliases import AgentPublicAliases
from .agent_public_default_method import AgentPublicDefaultMethod
from .agent_update import AgentUpdate
from .agent_update_default_method_type_0 import AgentUpdateDefaultMethodType0
from .agents_public import AgentsPublic
from .alias_public import AliasPublic
from .alias_set import AliasSet
from .aliases_public import AliasesPublic
from .artifact_public import ArtifactPublic
from .artifact_public_meta import ArtifactPublicMeta
from .artifact_table import ArtifactTable
from .body_add_network_version import BodyAddNetworkVersion
from .box_observation import BoxObservation
from .box_observation_dtype import BoxObservationDtype
from .discrete_observation import DiscreteObservation
from .episode_detail import EpisodeDetail
from .episode_in import EpisodeIn
from .episode_public import EpisodePublic
from .episode_result import EpisodeResult
from .episode_result_status import EpisodeResultStatus
from .episodes_in import EpisodesIn
from .episodes_public import EpisodesPublic
from .episodes_result import EpisodesResult
from .error_public import ErrorPublic
from .explain_batch_request import ExplainBatchRequest
from .explain_batch_request_methods_type_0_item import ExplainBatchRequestMethodsType0Item
from .explain_batch_request_style import ExplainBatchRequestStyle
from .explain_batch_response import ExplainBatchResponse
from .explain_batch_response_method import ExplainBatchResponseMethod
from .explain_batch_response_style import ExplainBatchResponseStyle
from .explain_request import ExplainRequest
from .explain_request_methods_type_0_item import ExplainRequestMethodsType0Item
from .explain_request_style import ExplainRequestStyle
from .explain_response import ExplainResponse
from .explain_response_method import ExplainResponseMethod
from .explain_response_style import ExplainResponseStyle
from .explain_result import ExplainResult
from .get_table_format import GetTableFormat
from .get_table_kind import GetTableKind
from .health import Health
from .http_validation_error import HTTPValidationError
from .memory_probability import MemoryProbability
from .probabilities import Probabilities
from .probability import Probability
from .ready import Ready
from .step_in import StepIn
from .step_public import StepPublic
from .validation_error import ValidationError
from .validation_error_context import ValidationErrorContext
from .version_create import VersionCreate
from .version_public import VersionPublic
from .version_public_kind import VersionPublicKind
from .version_public_methods_item import VersionPublicMethodsItem
from .versions_public import VersionsPublic

__all__ = (
    "ActionExplanation",
    "ActionSpec",
    "ActionWords",
    "AgentCreate",
    "AgentCreateDefaultMethod",
    "AgentPublic",
    "AgentPublicAliases",
    "AgentPublicDefaultMethod",
    "AgentsPublic",
    "AgentUpdate",
    "AgentUpdateDefaultMethodType0",
    "AliasesPublic",
    "AliasPublic",
    "AliasSet",
    "ArtifactPublic",
    "ArtifactPublicMeta",
    "ArtifactTable",
    "BodyAddNetworkVersion",
    "BoxObservation",
    "BoxObservationDtype",
    "DiscreteObservation",
    "EpisodeDetail",
    "EpisodeIn",
    "EpisodePublic",
    "EpisodeResult",
    "EpisodeResultStatus",
    "EpisodesIn",
    "EpisodesPublic",
    "EpisodesResult",
    "ErrorPublic",
    "ExplainBatchRequest",
    "ExplainBatchRequestMethodsType0Item",
    "ExplainBatchRequestStyle",
    "ExplainBatchResponse",
    "ExplainBatchResponseMethod",
    "ExplainBatchResponseStyle",
    "ExplainRequest",
    "ExplainRequestMethodsType0Item",
    "ExplainRequestStyle",
    "ExplainResponse",
    "ExplainResponseMethod",
    "ExplainResponseStyle",
    "ExplainResult",
    "GetTableFormat",
    "GetTableKind",
    "Health",
    "HTTPValidationError",
    "MemoryProbability",
    "Probabilities",
    "Probability",
    "Ready",
    "StepIn",
    "StepPublic",
    "ValidationError",
    "ValidationErrorContext",
    "VersionCreate",
    "VersionPublic",
    "VersionPublicKind",
    "VersionPublicMethodsItem",
    "VersionsPublic",
)
