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
from .calibration_brief import CalibrationBrief
from .calibration_brief_source import CalibrationBriefSource
from .calibration_public import CalibrationPublic
from .codebook import Codebook
from .codebook_columns import CodebookColumns
from .condition import Condition
from .condition_method_type_0 import ConditionMethodType0
from .condition_stats import ConditionStats
from .condition_style import ConditionStyle
from .consent import Consent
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
from .explain_batch_response_calibration_type_0 import ExplainBatchResponseCalibrationType0
from .explain_batch_response_method import ExplainBatchResponseMethod
from .explain_batch_response_style import ExplainBatchResponseStyle
from .explain_request import ExplainRequest
from .explain_request_methods_type_0_item import ExplainRequestMethodsType0Item
from .explain_request_style import ExplainRequestStyle
from .explain_response import ExplainResponse
from .explain_response_calibration_type_0 import ExplainResponseCalibrationType0
from .explain_response_method import ExplainResponseMethod
from .explain_response_style import ExplainResponseStyle
from .explain_result import ExplainResult
from .export_public import ExportPublic
from .export_ratings_format import ExportRatingsFormat
from .export_study_format import ExportStudyFormat
from .export_study_ratings_format import ExportStudyRatingsFormat
from .get_calibration_method_type_0 import GetCalibrationMethodType0
from .get_calibration_png_method_type_0 import GetCalibrationPngMethodType0
from .get_calibration_png_source import GetCalibrationPngSource
from .get_calibration_source_type_0 import GetCalibrationSourceType0
from .get_table_format import GetTableFormat
from .get_table_kind import GetTableKind
from .health import Health
from .http_validation_error import HTTPValidationError
from .item import Item
from .item_kind import ItemKind
from .item_summary import ItemSummary
from .item_summary_scope import ItemSummaryScope
from .live_public import LivePublic
from .memory_probability import MemoryProbability
from .method_calibration import MethodCalibration
from .method_calibration_method import MethodCalibrationMethod
from .method_calibration_source import MethodCalibrationSource
from .option import Option
from .participant_create import ParticipantCreate
from .participant_public import ParticipantPublic
from .participant_withdrawn import ParticipantWithdrawn
from .probabilities import Probabilities
from .probability import Probability
from .rating_create import RatingCreate
from .rating_create_method import RatingCreateMethod
from .rating_create_source import RatingCreateSource
from .rating_create_style import RatingCreateStyle
from .rating_public import RatingPublic
from .rating_public_method import RatingPublicMethod
from .ratings_public import RatingsPublic
from .ready import Ready
from .reliability_bin_public import ReliabilityBinPublic
from .response_row import ResponseRow
from .responses import Responses
from .responses_responses import ResponsesResponses
from .sample_create import SampleCreate
from .sample_public import SamplePublic
from .session_ask import SessionAsk
from .session_public import SessionPublic
from .session_public_stage import SessionPublicStage
from .statement_counts import StatementCounts
from .step_in import StepIn
from .step_public import StepPublic
from .study_create import StudyCreate
from .study_create_design import StudyCreateDesign
from .study_create_styles_item import StudyCreateStylesItem
from .study_public import StudyPublic
from .study_public_design import StudyPublicDesign
from .study_summary import StudySummary
from .style_summary import StyleSummary
from .test_result import TestResult
from .test_result_effect import TestResultEffect
from .test_result_name import TestResultName
from .trial_create import TrialCreate
from .trial_public import TrialPublic
from .trial_rating import TrialRating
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
    "CalibrationBrief",
    "CalibrationBriefSource",
    "CalibrationPublic",
    "Codebook",
    "CodebookColumns",
    "Condition",
    "ConditionMethodType0",
    "ConditionStats",
    "ConditionStyle",
    "Consent",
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
    "ExplainBatchResponseCalibrationType0",
    "ExplainBatchResponseMethod",
    "ExplainBatchResponseStyle",
    "ExplainRequest",
    "ExplainRequestMethodsType0Item",
    "ExplainRequestStyle",
    "ExplainResponse",
    "ExplainResponseCalibrationType0",
    "ExplainResponseMethod",
    "ExplainResponseStyle",
    "ExplainResult",
    "ExportPublic",
    "ExportRatingsFormat",
    "ExportStudyFormat",
    "ExportStudyRatingsFormat",
    "GetCalibrationMethodType0",
    "GetCalibrationPngMethodType0",
    "GetCalibrationPngSource",
    "GetCalibrationSourceType0",
    "GetTableFormat",
    "GetTableKind",
    "Health",
    "HTTPValidationError",
    "Item",
    "ItemKind",
    "ItemSummary",
    "ItemSummaryScope",
    "LivePublic",
    "MemoryProbability",
    "MethodCalibration",
    "MethodCalibrationMethod",
    "MethodCalibrationSource",
    "Option",
    "ParticipantCreate",
    "ParticipantPublic",
    "ParticipantWithdrawn",
    "Probabilities",
    "Probability",
    "RatingCreate",
    "RatingCreateMethod",
    "RatingCreateSource",
    "RatingCreateStyle",
    "RatingPublic",
    "RatingPublicMethod",
    "RatingsPublic",
    "Ready",
    "ReliabilityBinPublic",
    "ResponseRow",
    "Responses",
    "ResponsesResponses",
    "SampleCreate",
    "SamplePublic",
    "SessionAsk",
    "SessionPublic",
    "SessionPublicStage",
    "StatementCounts",
    "StepIn",
    "StepPublic",
    "StudyCreate",
    "StudyCreateDesign",
    "StudyCreateStylesItem",
    "StudyPublic",
    "StudyPublicDesign",
    "StudySummary",
    "StyleSummary",
    "TestResult",
    "TestResultEffect",
    "TestResultName",
    "TrialCreate",
    "TrialPublic",
    "TrialRating",
    "ValidationError",
    "ValidationErrorContext",
    "VersionCreate",
    "VersionPublic",
    "VersionPublicKind",
    "VersionPublicMethodsItem",
    "VersionsPublic",
)
