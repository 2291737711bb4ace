# A within-subjects study on the demo's deterministic navigation robot (`xrl serve --demo`):
# does a probability of success, with why not the other actions, help people understand the
# robot, and rely on it, more than its Q-values or no explanation at all? (Cruz et al., 2021,
# end of section 6.) Each participant meets the three conditions, in an order from a balanced
# Latin square (six orders for three conditions), so that whatever comes first does not bias
# the rest on average.
#
#   xrl study create examples/studies/navigation-explanations.yaml
#   curl -X POST localhost:8000/v1/studies/navigation-explanations/participants -d '{}' \
#        -H 'Content-Type: application/json'      # a participant's link
name: navigation-explanations
agent: navigation-deterministic
description: Probability of success with counterfactuals, Q-values, or no explanation.
design: within
seed: 2021
states: [room 0, room 2, room 4]
conditions:
  - {name: no-explanation, style: none}
  - {name: q-values, style: q_value}
  - {name: probability-counterfactuals, style: probability, counterfactuals: true}
items:
  - id: usefulness
    text: How useful was what the robot told you for understanding why it moved as it did?
    low: not useful at all
    high: very useful
  - id: go_on
    text: Would you let the robot carry on with this move?
    kind: choice
    options:
      - {value: "yes", label: "Yes, let it go on", score: 1}
      - {value: "no", label: "No, I would stop it", score: 0}
questionnaire:
  - {id: understood, text: "I understood why the robot chose its moves.", min: 1, max: 7,
     low: strongly disagree, high: strongly agree}
  - {id: trust, text: "I would trust this robot to find the table on its own.", min: 1, max: 7,
     low: strongly disagree, high: strongly agree}
  - {id: guessing, text: "The robot's choices felt like guesses to me.", min: 1, max: 7,
     low: strongly disagree, high: strongly agree, reverse: true}
  - {id: attention, text: "To show you are reading, choose 2 here.", min: 1, max: 5,
     expected: 2}
consent: |
  A small robot moves between six rooms, looking for a table. You will see nine of its moves;
  after each one, you say how useful its explanation was and whether you would let it go on.
  Then come four short questions. It takes about five minutes.

  No name, e-mail address or other personal data is asked or kept: your answers are stored
  under a code. You may stop at any time by closing this page. To withdraw later, send the
  researcher the code in your link: everything you answered will be deleted.
debrief: |
  Thank you for taking part. The robot explained its moves in three ways: with no
  explanation, with its Q-values (the numbers it learned), and with its probability of
  reaching the table, including why not each other move. We compare how useful each way was,
  and how often you let the robot go on. The order you met them in was set for you, so that it
  balances out over everyone.
