from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..models.agent_create_default_method import AgentCreateDefaultMethod
from ..types import UNSET, Unset
from typing import cast

if TYPE_CHECKING:
  from ..models.action_spec import ActionSpec
  from ..models.box_observation import BoxObservation
  from ..models.discrete_observation import DiscreteObservation
  from ..models.sample_create import SampleCreate





T = TypeVar("T", bound="AgentCreate")



@_attrs_define
class AgentCreate:
    """ 
        Attributes:
            goal (str): What success means, e.g. `reaching the table`.
            actions (list[ActionSpec]):
            observation (BoxObservation | DiscreteObservation):
            r_t (float): R_T, the reward on reaching the goal.
            gamma (float): Discount factor.
            name (str): URL-safe: letters, digits, . _ -
            description (str | Unset):  Default: ''.
            sigma (float | Unset): Transition stochasticity. Default: 0.0.
            temperature (float | None | Unset): Softmax temperature, where the agent uses one.
            r_min (float | None | Unset): Worst return, for normalised introspection on tasks with negative Q-values.
            default_method (AgentCreateDefaultMethod | Unset): Method the sentences use unless asked otherwise;
                `best_calibrated`: the one with the lowest Brier score on enough resolved statements (else introspection).
                Default: AgentCreateDefaultMethod.INTROSPECTION.
            min_evidence (int | Unset): Below this many tries of an action in a state, sentences say the evidence is thin.
                Default: 10.
            hedge_ece (float | None | Unset): Above this expected calibration error of the method leading an explanation,
                its sentence warns that the estimates have been off (null: never). Default: 0.15.
            calibration_min_n (int | Unset): Resolved statements a method needs before its calibration is reported in
                answers, hedges them or ranks it. Default: 30.
            samples (list[SampleCreate] | Unset): Image agents only: a few named observations (PNGs) for people to try on
                the agent's page; at most XRL_MAX_SAMPLES, each at most XRL_MAX_SAMPLE_BYTES.
     """

    goal: str
    actions: list[ActionSpec]
    observation: BoxObservation | DiscreteObservation
    r_t: float
    gamma: float
    name: str
    description: str | Unset = ''
    sigma: float | Unset = 0.0
    temperature: float | None | Unset = UNSET
    r_min: float | None | Unset = UNSET
    default_method: AgentCreateDefaultMethod | Unset = AgentCreateDefaultMethod.INTROSPECTION
    min_evidence: int | Unset = 10
    hedge_ece: float | None | Unset = 0.15
    calibration_min_n: int | Unset = 30
    samples: list[SampleCreate] | Unset = UNSET





    def to_dict(self) -> dict[str, Any]:
        from ..models.action_spec import ActionSpec # noqa: PLC0415
        from ..models.box_observation import BoxObservation # noqa: PLC0415
        from ..models.discrete_observation import DiscreteObservation # noqa: PLC0415
        from ..models.sample_create import SampleCreate # noqa: PLC0415
        goal = self.goal

        actions = []
        for actions_item_data in self.actions:
            actions_item = actions_item_data.to_dict()
            actions.append(actions_item)



        observation: dict[str, Any]
        if isinstance(self.observation, DiscreteObservation):
            observation = self.observation.to_dict()
        else:
            observation = self.observation.to_dict()


        r_t = self.r_t

        gamma = self.gamma

        name = self.name

        description = self.description

        sigma = self.sigma

        temperature: float | None | Unset
        if isinstance(self.temperature, Unset):
            temperature = UNSET
        else:
            temperature = self.temperature

        r_min: float | None | Unset
        if isinstance(self.r_min, Unset):
            r_min = UNSET
        else:
            r_min = self.r_min

        default_method: str | Unset = UNSET
        if not isinstance(self.default_method, Unset):
            default_method = self.default_method.value


        min_evidence = self.min_evidence

        hedge_ece: float | None | Unset
        if isinstance(self.hedge_ece, Unset):
            hedge_ece = UNSET
        else:
            hedge_ece = self.hedge_ece

        calibration_min_n = self.calibration_min_n

        samples: list[dict[str, Any]] | Unset = UNSET
        if not isinstance(self.samples, Unset):
            samples = []
            for samples_item_data in self.samples:
                samples_item = samples_item_data.to_dict()
                samples.append(samples_item)




        field_dict: dict[str, Any] = {}

        field_dict.update({
            "goal": goal,
            "actions": actions,
            "observation": observation,
            "r_t": r_t,
            "gamma": gamma,
            "name": name,
        })
        if description is not UNSET:
            field_dict["description"] = description
        if sigma is not UNSET:
            field_dict["sigma"] = sigma
        if temperature is not UNSET:
            field_dict["temperature"] = temperature
        if r_min is not UNSET:
            field_dict["r_min"] = r_min
        if default_method is not UNSET:
            field_dict["default_method"] = default_method
        if min_evidence is not UNSET:
            field_dict["min_evidence"] = min_evidence
        if hedge_ece is not UNSET:
            field_dict["hedge_ece"] = hedge_ece
        if calibration_min_n is not UNSET:
            field_dict["calibration_min_n"] = calibration_min_n
        if samples is not UNSET:
            field_dict["samples"] = samples

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.action_spec import ActionSpec # noqa: PLC0415
        from ..models.box_observation import BoxObservation # noqa: PLC0415
        from ..models.discrete_observation import DiscreteObservation # noqa: PLC0415
        from ..models.sample_create import SampleCreate # noqa: PLC0415
        d = dict(src_dict)
        goal = d.pop("goal")

        actions = []
        _actions = d.pop("actions")
        for actions_item_data in (_actions):
            actions_item = ActionSpec.from_dict(actions_item_data)



            actions.append(actions_item)


        def _parse_observation(data: object) -> BoxObservation | DiscreteObservation:
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                observation_type_0 = DiscreteObservation.from_dict(data)



                return observation_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            if not isinstance(data, dict):
                raise TypeError()
            observation_type_1 = BoxObservation.from_dict(data)



            return observation_type_1

        observation = _parse_observation(d.pop("observation"))


        r_t = d.pop("r_t")

        gamma = d.pop("gamma")

        name = d.pop("name")

        description = d.pop("description", UNSET)

        sigma = d.pop("sigma", UNSET)

        def _parse_temperature(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        temperature = _parse_temperature(d.pop("temperature", UNSET))


        def _parse_r_min(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        r_min = _parse_r_min(d.pop("r_min", UNSET))


        _default_method = d.pop("default_method", UNSET)
        default_method: AgentCreateDefaultMethod | Unset
        if isinstance(_default_method,  Unset):
            default_method = UNSET
        else:
            default_method = AgentCreateDefaultMethod(_default_method)




        min_evidence = d.pop("min_evidence", UNSET)

        def _parse_hedge_ece(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        hedge_ece = _parse_hedge_ece(d.pop("hedge_ece", UNSET))


        calibration_min_n = d.pop("calibration_min_n", UNSET)

        _samples = d.pop("samples", UNSET)
        samples: list[SampleCreate] | Unset = UNSET
        if _samples is not UNSET:
            samples = []
            for samples_item_data in _samples:
                samples_item = SampleCreate.from_dict(samples_item_data)



                samples.append(samples_item)


        agent_create = cls(
            goal=goal,
            actions=actions,
            observation=observation,
            r_t=r_t,
            gamma=gamma,
            name=name,
            description=description,
            sigma=sigma,
            temperature=temperature,
            r_min=r_min,
            default_method=default_method,
            min_evidence=min_evidence,
            hedge_ece=hedge_ece,
            calibration_min_n=calibration_min_n,
            samples=samples,
        )

        return agent_create

