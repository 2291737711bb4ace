from http import HTTPStatus
from typing import Any, cast
from urllib.parse import quote

import httpx

from ...client import AuthenticatedClient, Client
from ...types import Response, UNSET
from ... import errors

from ...models.consent import Consent
from ...models.error_public import ErrorPublic
from ...models.http_validation_error import HTTPValidationError
from ...models.session_public import SessionPublic
from typing import cast



def _get_kwargs(
    study: str,
    *,
    body: Consent,

) -> dict[str, Any]:
    headers: dict[str, Any] = {}


    

    

    _kwargs: dict[str, Any] = {
        "method": "post",
        "url": "/v1/studies/{study}/consent".format(study=quote(str(study), safe=""),),
    }

    _kwargs["json"] = body.to_dict()

    headers["Content-Type"] = "application/json"

    _kwargs["headers"] = headers
    return _kwargs



def _parse_response(*, client: AuthenticatedClient | Client, response: httpx.Response) -> ErrorPublic | HTTPValidationError | SessionPublic | None:
    if response.status_code == 200:
        response_200 = SessionPublic.from_dict(response.json())



        return response_200

    if response.status_code == 401:
        response_401 = ErrorPublic.from_dict(response.json())



        return response_401

    if response.status_code == 403:
        response_403 = ErrorPublic.from_dict(response.json())



        return response_403

    if response.status_code == 404:
        response_404 = ErrorPublic.from_dict(response.json())



        return response_404

    if response.status_code == 408:
        response_408 = ErrorPublic.from_dict(response.json())



        return response_408

    if response.status_code == 409:
        response_409 = ErrorPublic.from_dict(response.json())



        return response_409

    if response.status_code == 413:
        response_413 = ErrorPublic.from_dict(response.json())



        return response_413

    if response.status_code == 422:
        response_422 = HTTPValidationError.from_dict(response.json())



        return response_422

    if response.status_code == 503:
        response_503 = ErrorPublic.from_dict(response.json())



        return response_503

    if client.raise_on_unexpected_status:
        raise errors.UnexpectedStatus(response.status_code, response.content)
    else:
        return None


def _build_response(*, client: AuthenticatedClient | Client, response: httpx.Response) -> Response[ErrorPublic | HTTPValidationError | SessionPublic]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    study: str,
    *,
    client: AuthenticatedClient | Client,
    body: Consent,

) -> Response[ErrorPublic | HTTPValidationError | SessionPublic]:
    """ Give Consent

     The participant agrees to the consent text: they are assigned their conditions.

    Args:
        study (str): The study's name: letters, digits, . _ -
        body (Consent):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ErrorPublic | HTTPValidationError | SessionPublic]
     """


    kwargs = _get_kwargs(
        study=study,
body=body,

    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)

def sync(
    study: str,
    *,
    client: AuthenticatedClient | Client,
    body: Consent,

) -> ErrorPublic | HTTPValidationError | SessionPublic | None:
    """ Give Consent

     The participant agrees to the consent text: they are assigned their conditions.

    Args:
        study (str): The study's name: letters, digits, . _ -
        body (Consent):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ErrorPublic | HTTPValidationError | SessionPublic
     """


    return sync_detailed(
        study=study,
client=client,
body=body,

    ).parsed

async def asyncio_detailed(
    study: str,
    *,
    client: AuthenticatedClient | Client,
    body: Consent,

) -> Response[ErrorPublic | HTTPValidationError | SessionPublic]:
    """ Give Consent

     The participant agrees to the consent text: they are assigned their conditions.

    Args:
        study (str): The study's name: letters, digits, . _ -
        body (Consent):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ErrorPublic | HTTPValidationError | SessionPublic]
     """


    kwargs = _get_kwargs(
        study=study,
body=body,

    )

    response = await client.get_async_httpx_client().request(
        **kwargs
    )

    return _build_response(client=client, response=response)

async def asyncio(
    study: str,
    *,
    client: AuthenticatedClient | Client,
    body: Consent,

) -> ErrorPublic | HTTPValidationError | SessionPublic | None:
    """ Give Consent

     The participant agrees to the consent text: they are assigned their conditions.

    Args:
        study (str): The study's name: letters, digits, . _ -
        body (Consent):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ErrorPublic | HTTPValidationError | SessionPublic
     """


    return (await asyncio_detailed(
        study=study,
client=client,
body=body,

    )).parsed
