# `flexifly bench planning`: a third held-out set (issue 26), written in the fifteenth session by the integrator, who
# changed no planner code in that session; the engineer who changed the planner never saw this file, and it was
# committed before it was run. Every entry is held out (only scored, never tuned on). Same fields as
# bench_phrasings.yaml; none is copied from the other sets or from the tests. Seven entries that the planner's
# engineer had written word for word into their development set (dev3) the same day were removed at the merge,
# unrun: the engineer had seen them.
#
# `_floor` is a made-up floor plan of this file's own (no built-in space): the entries of the group `floor` are
# planned with it (ids as in a floor plan, kind, centre x, y in metres).

_floor:
  - {id: marias_desk, kind: desk, x: 1.5, y: 1.5}
  - {id: desk3, kind: desk, x: 5.5, y: 1.5}
  - {id: armchair4, kind: armchair, x: 2.0, y: 5.5}
  - {id: armchair5, kind: armchair, x: 6.5, y: 5.5}
  - {id: sofa2, kind: sofa, x: 4.0, y: 6.8}
  - {id: bed2, kind: bed, x: 8.5, y: 1.0}
  - {id: dining_table, kind: table, x: 3.5, y: 3.5}
  - {id: heater2, kind: heater, x: 7.2, y: 6.0}
  - {id: ravis_stool, kind: stool, x: 5.0, y: 3.8}
  - {id: study_window_1, kind: window, x: 0.0, y: 5.5}

find:
  - {c: "where on earth are my car keys", legs: [id:camera:present], target: keys, tags: [colloquial]}
  - {c: "help me look for my mobile", legs: [id:camera:present], target: phone, tags: [colloquial]}
  - {c: "has anyone seen my purse", legs: [id:camera:present], target: wallet, tags: [colloquial]}
  - {c: "where did the telly remote end up", legs: [id:camera:present], target: remote, tags: [colloquial]}
  - {c: "find my backpack please", legs: [id:camera:present], target: bag}
  - {c: "wher is my wallett", legs: [id:camera:present], target: wallet, tags: [typo]}
  - {c: "lost my headphones again", legs: [id:camera:present], target: headphones}
  - {c: "could you track down my umbrella", legs: [id:camera:present], target: umbrella}
  - {c: "where's my notebook computer", legs: [id:camera:present], target: laptop}
  - {c: "spot my water bottle for me", legs: [id:camera:present], target: bottle}
  - {c: "my coffee mug has vanished", legs: [id:camera:present], target: cup, tags: [colloquial]}
  - {c: "where did I leave my book", legs: [id:camera:present], target: book}
  - {c: "fnd my phne", legs: [id:camera:present], target: phone, tags: [typo]}
  - {c: "the cat's hiding somewhere, find her", legs: [id:camera:present], target: cat}
  - {c: "which room is the puppy in", legs: [id:camera:present], target: dog}
  - {c: "where is my jacket", legs: [id:camera:present], target: jacket}
  - {c: "I need my specs, where are they", legs: [id:camera:present], target: glasses, tags: [colloquial]}
  - {c: "search for my watch", legs: [id:camera:present], target: watch}
  - {c: "where did my son put his ball", legs: [id:camera:present], target: ball}

person:
  - {c: "is somebody in the kitchen", legs: [state:camera:present], target: person}
  - {c: "where is my daughter", legs: [id:camera:present], target: person}
  - {c: "is the bathroom occupied", legs: [state:camera:present], target: person}
  - {c: "is there anybody in the lab right now", legs: [state:camera:present], target: person}
  - {c: "where's grandma", legs: [id:camera:present], target: person}
  - {c: "is the sofa taken", legs: [state:camera:present], target: person}
  - {c: "can I sit on the couch, is it free", legs: [state:camera:absent], target: person}
  - {c: "where has my husband gone", legs: [id:camera:present], target: person}
  - {c: "is anyone sitting in the office", legs: [state:camera:present], target: person}

place:
  - {c: "I'm freezing, where's warm", legs: [id:temperature:maximum], tags: [indirect, colloquial]}
  - {c: "I'm sweating buckets, where's the coolest spot", legs: [id:temperature:minimum], tags: [indirect]}
  - {c: "find me the warmest chair", legs: [id:temperature:maximum]}
  - {c: "which seat is the chilliest", legs: [id:temperature:minimum]}
  - {c: "my feet are like ice, where can I sit", legs: [id:temperature:maximum], tags: [indirect]}
  - {c: "where is it sunniest", legs: [id:light:maximum]}
  - {c: "which spot is the gloomiest", legs: [id:light:minimum], tags: [colloquial]}
  - {c: "I want to do a jigsaw, where is there good light", legs: [id:light:maximum], tags: [indirect]}
  - {c: "the light is giving me a migraine, where's darker", legs: [id:light:minimum], tags: [indirect, direction]}
  - {c: "my skin feels dry, where's the most humid seat", legs: [id:humidity:maximum], tags: [indirect]}
  - {c: "find me a spot with more moisture in the air", legs: [id:humidity:maximum], tags: [direction]}
  - {c: "where is it least damp", legs: [id:humidity:minimum], tags: [direction]}
  - {c: "where's the driest place to sit", legs: [id:humidity:minimum]}
  - {c: "where is the air stuffiest", legs: [id:co2:maximum]}
  - {c: "I feel drowsy, where is the air freshest", legs: [id:co2:minimum], tags: [indirect]}
  - {c: "where's the dustiest corner", legs: [id:pm25:maximum]}
  - {c: "find the place with the cleanest air for my asthma", legs: [id:pm25:minimum], tags: [indirect]}
  - {c: "whch seat is hotest", legs: [id:temperature:maximum], tags: [typo]}
  - {c: "where's the brightst desk", legs: [id:light:maximum], tags: [typo]}
  - {c: "a cooler place to work would be good", legs: [id:temperature:minimum], tags: [direction]}
  - {c: "somewhere less bright please", legs: [id:light:minimum], tags: [direction]}
  - {c: "where's a warmer spot than this", legs: [id:temperature:maximum], tags: [direction]}
  - {c: "I don't want to sit anywhere cold", legs: [id:temperature:maximum], tags: [direction]}
  - {c: "where can I sit away from the glare", legs: [id:light:minimum], tags: [direction]}
  - {c: "which desk gets the most daylight", legs: [id:light:maximum]}

compare:
  - {c: "which room is coldest", legs: [id:temperature:minimum], target: room}
  - {c: "what's the most humid room in the flat", legs: [id:humidity:maximum], target: room}
  - {c: "which room has the brightest light", legs: [id:light:maximum], target: room}
  - {c: "is the bedroom warmer than the kitchen", legs: [id:temperature:maximum]}
  - {c: "dustiest room?", legs: [id:pm25:maximum], target: room}

state:
  - {c: "have I left the cooker on", legs: [state:temperature:above_ambient], target: stove}
  - {c: "is the stove still burning", legs: [state:temperature:above_ambient], target: stove}
  - {c: "have I left a gas ring lit under the pan", legs: [state:temperature:above_ambient], target: stove, tags: [colloquial]}
  - {c: "did the kettle get switched off", legs: [state:temperature:above_ambient], target: kettle}
  - {c: "is water still running in the sink", legs: [state:humidity:above_ambient], target: faucet}
  - {c: "is the shower going", legs: [state:humidity:above_ambient], target: shower, tags: [colloquial]}
  - {c: "did somebody leave the fridge open", legs: [state:temperature:below_ambient], target: fridge}
  - {c: "are the lights on in the bedroom", legs: [state:light:above_ambient], target: lamp}
  - {c: "did I switch the lamp off", legs: [state:light:above_ambient], target: lamp}
  - {c: "is something smoking in the kitchen", legs: [state:pm25:above_ambient]}
  - {c: "is the hob off", legs: [state:temperature:above_ambient], target: stove}
  - {c: "is the stov on", legs: [state:temperature:above_ambient], target: stove, tags: [typo]}
  - {c: "is my phone on the table", legs: [state:camera:present], target: phone}
  - {c: "is the cat asleep on the bed", legs: [state:camera:present], target: cat}
  - {c: "are my keys in the hall", legs: [state:camera:present], target: keys}
  - {c: "has the ethanol spilled in the lab", legs: [state:alcohol:above_ambient]}
  - {c: "is the radiator on in the lounge", legs: [state:temperature:above_ambient], tags: [colloquial]}
  - {c: "is the oven still on", legs: [state:temperature:above_ambient], target: stove}

measure:
  - {c: "how hot is it in the kitchen", legs: [state:temperature:measure]}
  - {c: "tell me the humidity in the bedroom", legs: [state:humidity:measure]}
  - {c: "how many lux at the desk", legs: [state:light:measure]}
  - {c: "what's the carbon dioxide level in the meeting room", legs: [state:co2:measure]}
  - {c: "measure the dust in the living room", legs: [state:pm25:measure]}
  - {c: "what's the temp in here", legs: [state:temperature:measure], tags: [colloquial]}
  - {c: "how damp is the basement", legs: [state:humidity:measure]}
  - {c: "what is the air quality like in the bedroom", legs: [state:pm25:measure, state:co2:measure]}
  - {c: "hw warm is the lounge", legs: [state:temperature:measure], tags: [typo]}
  - {c: "how cold is the nursery", legs: [state:temperature:measure]}
  - {c: "what's the humidity reading", legs: [state:humidity:measure]}

watch:
  - {c: "let me know if the milk boils over", legs: [surveillance:humidity:above_ambient]}
  - {c: "tell me if the stew starts to burn", legs: [surveillance:pm25:above_ambient]}
  - {c: "watch the oven while I'm in the shower", legs: [surveillance:temperature:above_ambient]}
  - {c: "tell me if anyone comes into the office", legs: [surveillance:camera:present], target: person}
  - {c: "keep an eye on the toddler", legs: [surveillance:camera:present], target: person, tags: [lookafter]}
  - {c: "look after the flat this weekend", legs: ["surveillance:?:?"], ask: target, tags: [lookafter]}
  - {c: "watch over the lounge for me", legs: ["surveillance:?:?"], ask: target, tags: [lookafter]}
  - {c: "alert me if the bathroom gets too steamy", legs: [surveillance:humidity:above_ambient]}
  - {c: "tell me if the lab gets too hot", legs: [surveillance:temperature:above_ambient]}
  - {c: "let me know if the co2 goes up in the classroom", legs: [surveillance:co2:above_ambient]}
  - {c: "let me know if someone takes my laptop", legs: [surveillance:camera:absent], target: laptop}
  - {c: "let me know when the cat leaves the bedroom", legs: [surveillance:camera:absent], target: cat}
  - {c: "warn me about any chemical spill", legs: [surveillance:alcohol:above_ambient]}
  - {c: "watch for water leaking in the laundry room", legs: [surveillance:humidity:above_ambient]}
  - {c: "keep an eye on the rice so it doesn't burn", legs: [surveillance:pm25:above_ambient], tags: [lookafter]}
  - {c: "tell me if the lights go off in the hall", legs: [surveillance:light:below_ambient]}
  - {c: "message me if the soup boils", legs: [surveillance:humidity:above_ambient]}
  - {c: "give me a shout if something catches fire", legs: [surveillance:pm25:above_ambient], tags: [colloquial]}
  - {c: "monitor the nursery overnight for anyone coming in", legs: [surveillance:camera:present], target: person}

deliver:
  - {c: "bring me my pills", legs: [actuation:actuator:deliver_to], payload: medicine}
  - {c: "could you fetch me some water", legs: [actuation:actuator:deliver_to], payload: water}
  - {c: "I need my medication", legs: [actuation:actuator:deliver_to], payload: medicine}
  - {c: "I'm peckish, bring me a bite to eat", legs: [actuation:actuator:deliver_to], payload: snack, tags: [indirect]}
  - {c: "I'm so thirsty", legs: [actuation:actuator:deliver_to], payload: water, tags: [indirect]}
  - {c: "take grandma her medicine", legs: [actuation:actuator:deliver_to], payload: medicine}
  - {c: "water the fern in the hall", legs: [actuation:actuator:deliver_to], payload: water}
  - {c: "scatter some seeds on the balcony", legs: [actuation:actuator:deliver_to], payload: seeds}
  - {c: "put mouse poison in the garage", legs: [actuation:actuator:deliver_to], payload: poison}
  - {c: "my back hurts, bring me a painkiller", legs: [actuation:actuator:deliver_to], payload: medicine, tags: [indirect]}
  - {c: "fetch me some crisps", legs: [actuation:actuator:deliver_to], payload: snack}
  - {c: "bring me watter", legs: [actuation:actuator:deliver_to], payload: water, tags: [typo]}
  - {c: "gimme summat to munch", legs: [actuation:actuator:deliver_to], payload: snack, tags: [colloquial]}
  - {c: "deliver my vitamins to me", legs: [actuation:actuator:deliver_to], payload: medicine}
  - {c: "bring some water to dad", legs: [actuation:actuator:deliver_to], payload: water}
  - {c: "can you drop off my meds", legs: [actuation:actuator:deliver_to], payload: medicine, tags: [colloquial]}
  - {c: "I fancy something sweet, bring me a treat", legs: [actuation:actuator:deliver_to], payload: snack, tags: [indirect]}

sense_act:
  - {c: "put the poison wherever it's warmest", legs: [id:temperature:maximum, actuation:actuator:deliver_to], payload: poison}
  - {c: "sow the seeds in the brightest spot", legs: [id:light:maximum, actuation:actuator:deliver_to], payload: seeds}
  - {c: "water the plant that's in the driest air", legs: [id:humidity:minimum, actuation:actuator:deliver_to], payload: water}
  - {c: "leave rat poison in the most humid corner", legs: [id:humidity:maximum, actuation:actuator:deliver_to], payload: poison}
  - {c: "find the darkest place and put the bait there", legs: [id:light:minimum, actuation:actuator:deliver_to], payload: poison}
  - {c: "drop the seeds where it's warmest", legs: [id:temperature:maximum, actuation:actuator:deliver_to], payload: seeds}

multi:
  - {c: "look for my keys and also my purse", legs: [id:camera:present, id:camera:present]}
  - {c: "where are my phone and my headphones", legs: [id:camera:present, id:camera:present]}
  - {c: "bring me water and my medicine", legs: [actuation:actuator:deliver_to, actuation:actuator:deliver_to]}
  - {c: "is the stove on and is the tap running", legs: [state:temperature:above_ambient, state:humidity:above_ambient]}
  - {c: "find a warm and bright place to sit", legs: [id:temperature:maximum, id:light:maximum]}
  - {c: "what's the temperature and the light level in the office", legs: [state:temperature:measure, state:light:measure]}
  - {c: "find my glasses, then bring me my pills", legs: [id:camera:present, actuation:actuator:deliver_to]}
  - {c: "a humid and shady spot for my fern", legs: [id:humidity:maximum, id:light:minimum]}
  - {c: "check the kettle and then find the remote", legs: [state:temperature:above_ambient, id:camera:present]}

describe:
  - {c: "what's been left on the kitchen table", legs: [state:camera:describe]}
  - {c: "tell me what's in the hall", legs: [state:camera:describe]}
  - {c: "what's lying on the sofa", legs: [state:camera:describe]}
  - {c: "describe what is in the living room at the moment", legs: [state:camera:describe]}
  - {c: "what is on the shelf", legs: [state:camera:describe]}

clarify:
  - {c: "where's the best place for me", legs: ["id:?:?"], ask: criterion}
  - {c: "find a nice place to sit", legs: ["id:?:?"], ask: criterion}
  - {c: "where would my bonsai be happiest", legs: ["id:?:?"], ask: criterion}
  - {c: "which seat is ideal", legs: ["id:?:?"], ask: criterion}
  - {c: "where is it", legs: ["id:?:?"], ask: target}
  - {c: "can you find that thing", legs: ["id:?:?"], ask: target}
  - {c: "is that still on?", legs: ["state:?:?"], ask: target}
  - {c: "bring it to me", legs: ["actuation:?:?"], ask: payload}
  - {c: "fetch me something please", legs: ["actuation:?:?"], ask: payload}
  - {c: "keep watch on the office", legs: ["surveillance:?:?"], ask: target}
  - {c: "watch out for me", legs: ["surveillance:?:?"], ask: target, tags: [colloquial]}
  - {c: "I've lost something", legs: ["id:?:?"], ask: target}
  - {c: "the most comfortable chair please", legs: ["id:?:?"], ask: criterion}

refuse:
  - {c: "switch off the telly", refuse: true}
  - {c: "open the curtains", refuse: true}
  - {c: "will it be windy later", refuse: true}
  - {c: "put some music on", refuse: true}
  - {c: "set a timer for the eggs", refuse: true}
  - {c: "which room is the noisiest", refuse: true}
  - {c: "is the back door locked", refuse: true}
  - {c: "brew me a coffee", refuse: true}
  - {c: "order a pizza", refuse: true}
  - {c: "where is the phone signal strongest", refuse: true}
  - {c: "tidy up the living room", refuse: true}
  - {c: "email my boss", refuse: true}
  - {c: "how cold is it in the garden outside", refuse: true}
  - {c: "turn the heating up", refuse: true}

bad_input:
  - {c: ". . .", refuse: true}
  - {c: "👍👍👍", refuse: true}
  - {c: "?? !!", refuse: true}
  - {c: "我的手机在哪里", refuse: true}
  - {c: "find my phone ", repeat: 800, refuse: true}
  - {c: "blah blah blah", refuse: true}
  - {c: "🔥🔥", refuse: true}

floor:
  - {c: "is my phone on Maria's desk?", legs: [state:camera:present], target: marias desk, tags: [floor]}
  - {c: "bring my tablets to Ravi's stool", legs: [actuation:actuator:deliver_to], target: ravis stool, payload: medicine, tags: [floor]}
  - {c: "is the armchair near the window free right now", legs: [state:camera:absent], target: armchair 4, tags: [floor]}
  - {c: "how warm is it at Maria's desk", legs: [state:temperature:measure], target: marias desk, tags: [floor]}
  - {c: "what's on desk 3", legs: [state:camera:describe], target: desk 3, tags: [floor]}
  - {c: "is anyone in the armchair next to the heater", legs: [state:camera:present], target: armchair 5, tags: [floor]}
  - {c: "bring some water to the sofa", legs: [actuation:actuator:deliver_to], target: sofa 2, payload: water, tags: [floor]}
  - {c: "is somebody sitting in the armchair?", legs: [state:camera:present], ask: target, tags: [floor]}
  - {c: "what's the humidity by the bed", legs: [state:humidity:measure], target: bed 2, tags: [floor]}
  - {c: "is Ravi's stool free", legs: [state:camera:absent], target: ravis stool, tags: [floor]}
  - {c: "take a snack to the armchair near the heater", legs: [actuation:actuator:deliver_to], target: armchair 5, payload: snack, tags: [floor]}
  - {c: "what's on the dining table", legs: [state:camera:describe], target: dining table, tags: [floor]}
