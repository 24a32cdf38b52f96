# `flexifly bench planning`: a second held-out set (issue 26), written before the planner was
# changed in that session and without running the planner on it; every entry is held out (only scored, never
# tuned on). The first file's held-out half stopped being one when its misses were fixed in the previous session.
# Ten first-draft entries that a test already used were reworded before any was looked at. Same fields as
# bench_phrasings.yaml; kept apart from the tests' examples (tests/test_planning_bench.py).
#
# `_floor` is a made-up floor plan (no built-in space): the entries of the group `floor` are planned with it, the
# way a Session hands the planner its space's items (ids as in a floor plan, kind, centre x, y in metres).

_floor:
  - {id: toms_desk, kind: desk, x: 2.0, y: 1.0}
  - {id: desk2, kind: desk, x: 6.0, y: 1.0}
  - {id: armchair1, kind: armchair, x: 1.0, y: 6.0}
  - {id: armchair2, kind: armchair, x: 7.0, y: 6.0}
  - {id: sofa1, kind: sofa, x: 4.0, y: 7.0}
  - {id: bookshelf1, kind: bookshelf, x: 8.0, y: 3.0}
  - {id: lisas_chair, kind: chair, x: 4.0, y: 3.0}
  - {id: radiator1, kind: radiator, x: 7.5, y: 6.5}
  - {id: table1, kind: table, x: 3.0, y: 4.5}
  - {id: lounge_window_1, kind: window, x: 0.0, y: 6.0}

find:
  - {c: "where the heck did I put my keys", legs: [id:camera:present], target: keys, tags: [colloquial]}
  - {c: "can't find my glasses anywhere, can you help", legs: [id:camera:present], target: glasses}
  - {c: "my phone's gone walkabout", legs: [id:camera:present], target: phone, tags: [colloquial]}
  - {c: "I put my wallet down somewhere and now it's gone", legs: [id:camera:present], target: wallet}
  - {c: "pls find my charger", legs: [id:camera:present], target: charger, tags: [colloquial]}
  - {c: "where is my rucksack", legs: [id:camera:present], target: bag}
  - {c: "seen my earphones?", legs: [id:camera:present], target: headphones, tags: [colloquial]}
  - {c: "locate my smartwatch", legs: [id:camera:present], target: watch}
  - {c: "whre are my sunglases", legs: [id:camera:present], target: glasses, tags: [typo]}
  - {c: "wheres the remoet", legs: [id:camera:present], target: remote, tags: [typo]}
  - {c: "look for my trainers", legs: [id:camera:present], target: shoes, tags: [colloquial]}
  - {c: "where's my scarf", legs: [id:camera:present], target: scarf}
  - {c: "where have my specs got to", legs: [id:camera:present], target: glasses, tags: [colloquial]}
  - {c: "find the kitten", legs: [id:camera:present], target: cat}
  - {c: "where has the dog got to", legs: [id:camera:present], target: dog, tags: [colloquial]}
  - {c: "any idea where my laptop went", legs: [id:camera:present], target: laptop}
  - {c: "the tv clicker, where is it", legs: [id:camera:present], target: remote, tags: [colloquial]}
  - {c: "I've lost my keyring", legs: [id:camera:present], target: keys}

person:
  - {c: "is anyone home?", legs: [state:camera:present], target: person}
  - {c: "where's my wife", legs: [id:camera:present], target: person}
  - {c: "is there someone in the office", legs: [state:camera:present], target: person}
  - {c: "is someone sat in the armchair", legs: [state:camera:present], target: person}
  - {c: "where are the children", legs: [id:camera:present], target: person}
  - {c: "is grandad in the bedroom", legs: [state:camera:present], target: person}
  - {c: "is the sofa free for me to sit on", legs: [state:camera:absent], target: person}
  - {c: "who is in the lounge right now", legs: [state:camera:present], target: person}
  - {c: "find my son", legs: [id:camera:present], target: person}

place:
  - {c: "I'm shivering, where should I sit", legs: [id:temperature:maximum], tags: [indirect]}
  - {c: "I feel overheated, find me a cooler seat", legs: [id:temperature:minimum], tags: [indirect]}
  - {c: "where's the toastiest spot", legs: [id:temperature:maximum], tags: [colloquial]}
  - {c: "is there somewhere I can warm my hands", legs: [id:temperature:maximum], tags: [indirect]}
  - {c: "where's the least stuffy seat", legs: [id:co2:minimum], tags: [direction]}
  - {c: "it's really muggy, where can I sit where the air is drier", legs: [id:humidity:minimum], tags: [direction, indirect]}
  - {c: "my eyes hurt from the light, find a dim corner", legs: [id:light:minimum], tags: [indirect]}
  - {c: "where's the best light for sewing", legs: [id:light:maximum], tags: [indirect]}
  - {c: "a humid spot for my orchid please", legs: [id:humidity:maximum]}
  - {c: "where's the coldest seat in the house", legs: [id:temperature:minimum]}
  - {c: "I need more light to read by, where should I go", legs: [id:light:maximum], tags: [direction, indirect]}
  - {c: "find me a spot with less dust", legs: [id:pm25:minimum], tags: [direction]}
  - {c: "where can I get some fresh air", legs: [id:co2:minimum]}
  - {c: "which spot has the dampest air", legs: [id:humidity:maximum]}
  - {c: "warmist chair?", legs: [id:temperature:maximum], tags: [typo]}
  - {c: "where is the darkst spot", legs: [id:light:minimum], tags: [typo]}
  - {c: "find a brighter place for the seedlings", legs: [id:light:maximum], tags: [direction]}
  - {c: "I'm roasting, where's cooler", legs: [id:temperature:minimum], tags: [colloquial, indirect]}
  - {c: "find me somewhere not so chilly", legs: [id:temperature:maximum], tags: [direction]}
  - {c: "where can I sit out of the draught", legs: [id:temperature:maximum], tags: [direction]}
  - {c: "which desk has the cleanest air", legs: [id:pm25:minimum]}
  - {c: "where is the air less humid", legs: [id:humidity:minimum], tags: [direction]}
  - {c: "my allergies are bad, where's the least dusty chair", legs: [id:pm25:minimum], tags: [indirect]}
  - {c: "sitting somewhere cosy would be nice", legs: [id:temperature:maximum], tags: [colloquial]}

compare:
  - {c: "which room is the warmest right now", legs: [id:temperature:maximum], target: room}
  - {c: "what room has the most humidity", legs: [id:humidity:maximum], target: room}
  - {c: "which of the rooms is darkest", legs: [id:light:minimum], target: room}
  - {c: "is the kitchen or the lounge warmer", legs: [id:temperature:maximum]}
  - {c: "which room's got the stalest air", legs: [id:co2:maximum], target: room, tags: [colloquial]}
  - {c: "which room is brightest at the moment", legs: [id:light:maximum], target: room}
  - {c: "least humid room?", legs: [id:humidity:minimum], target: room}

state:
  - {c: "did I leave the hob on", legs: [state:temperature:above_ambient], target: stove}
  - {c: "is the gas still on under the pan", legs: [state:temperature:above_ambient], target: stove, tags: [colloquial]}
  - {c: "is the oven still warm from earlier", legs: [state:temperature:above_ambient], target: stove}
  - {c: "have I left the kettle on", legs: [state:temperature:above_ambient], target: kettle}
  - {c: "is the tap still running in the bathroom", legs: [state:humidity:above_ambient], target: faucet}
  - {c: "did someone leave the freezer door open", legs: [state:temperature:below_ambient], target: fridge}
  - {c: "did I leave the kitchen light on", legs: [state:light:above_ambient], target: lamp}
  - {c: "is the heating on in the bedroom", legs: [state:temperature:above_ambient], tags: [colloquial]}
  - {c: "is the toaster on", legs: [state:temperature:above_ambient]}
  - {c: "is the iron still hot", legs: [state:temperature:above_ambient]}
  - {c: "is anything burning", legs: [state:pm25:above_ambient]}
  - {c: "can you check if the stove's off", legs: [state:temperature:above_ambient], target: stove}
  - {c: "is the kettel on", legs: [state:temperature:above_ambient], target: kettle, tags: [typo]}
  - {c: "is the showr still on", legs: [state:humidity:above_ambient], target: shower, tags: [typo]}
  - {c: "is my laptop on the desk", legs: [state:camera:present], target: laptop}
  - {c: "is the dog in his bed", legs: [state:camera:present], target: dog}
  - {c: "is there water leaking under the sink", legs: [state:humidity:above_ambient]}
  - {c: "has someone spilt solvent in the lab", legs: [state:alcohol:above_ambient], tags: [colloquial]}
  - {c: "is it stuffy in the meeting room", legs: [state:co2:measure]}
  - {c: "is the hob on or off", legs: [state:temperature:above_ambient], target: stove}

measure:
  - {c: "what temperature is it in the lounge", legs: [state:temperature:measure]}
  - {c: "how humid's the bathroom", legs: [state:humidity:measure], tags: [colloquial]}
  - {c: "what's the light like at my desk", legs: [state:light:measure]}
  - {c: "how much co2 is in the office", legs: [state:co2:measure]}
  - {c: "what's the dust level in the nursery", legs: [state:pm25:measure]}
  - {c: "how's the air in here", legs: [state:pm25:measure, state:co2:measure], tags: [colloquial]}
  - {c: "read me the temperature", legs: [state:temperature:measure]}
  - {c: "how warm is it by the heater", legs: [state:temperature:measure]}
  - {c: "whats the humidty in the kitchen", legs: [state:humidity:measure], tags: [typo]}
  - {c: "check the temperature in all the rooms", legs: [state:temperature:measure]}
  - {c: "how bright is it in the hall", legs: [state:light:measure]}
  - {c: "what are the co2 readings in the lab", legs: [state:co2:measure]}
  - {c: "how chilly is the basement", legs: [state:temperature:measure]}

watch:
  - {c: "let me know if the pasta boils over", legs: [surveillance:humidity:above_ambient]}
  - {c: "tell me if the toast burns", legs: [surveillance:pm25:above_ambient]}
  - {c: "keep an eye on the oven while I'm out", legs: [surveillance:temperature:above_ambient], tags: [lookafter]}
  - {c: "watch the nursery and tell me if anyone goes in", legs: [surveillance:camera:present], target: person}
  - {c: "look after the baby while I have a bath", legs: [surveillance:camera:present], target: person, tags: [lookafter]}
  - {c: "keep an eye on the house while I'm at work", legs: ["surveillance:?:?"], ask: target, tags: [lookafter]}
  - {c: "mind the kitchen for me", legs: ["surveillance:?:?"], ask: target, tags: [lookafter, colloquial]}
  - {c: "alert me if the humidity in the bathroom gets too high", legs: [surveillance:humidity:above_ambient]}
  - {c: "tell me if it gets too warm in the server room", legs: [surveillance:temperature:above_ambient]}
  - {c: "warn me if the air gets stuffy in the meeting room", legs: [surveillance:co2:above_ambient]}
  - {c: "let me know if my phone goes missing", legs: [surveillance:camera:absent], target: phone}
  - {c: "tell me when the dog leaves the kitchen", legs: [surveillance:camera:absent], target: dog}
  - {c: "shout if anything spills on the bench", legs: [surveillance:alcohol:above_ambient], tags: [colloquial]}
  - {c: "watch for leaks in the basement tonight", legs: [surveillance:humidity:above_ambient]}
  - {c: "mind the curry so it doesn't catch", legs: [surveillance:pm25:above_ambient], tags: [lookafter, colloquial]}
  - {c: "tell me if it gets dark in the living room", legs: [surveillance:light:below_ambient]}
  - {c: "lemme know if the kettle boils", legs: [surveillance:humidity:above_ambient], tags: [colloquial]}
  - {c: "ping me when the soup starts smoking", legs: [surveillance:pm25:above_ambient], tags: [colloquial]}

deliver:
  - {c: "bring me my tablets please", legs: [actuation:actuator:deliver_to], payload: medicine}
  - {c: "can I get a glass of water", legs: [actuation:actuator:deliver_to], payload: water, tags: [colloquial]}
  - {c: "fetch my inhaler, quick", legs: [actuation:actuator:deliver_to], payload: medicine}
  - {c: "I'm starving, bring me something to eat", legs: [actuation:actuator:deliver_to], payload: snack, tags: [indirect]}
  - {c: "my throat is parched, can you bring me some water", legs: [actuation:actuator:deliver_to], payload: water, tags: [indirect]}
  - {c: "bring grandad his pills", legs: [actuation:actuator:deliver_to], payload: medicine}
  - {c: "take some water to the plant on the windowsill", legs: [actuation:actuator:deliver_to], payload: water}
  - {c: "put birdseed on the windowsill", legs: [actuation:actuator:deliver_to], payload: seeds}
  - {c: "leave some rat poison in the basement", legs: [actuation:actuator:deliver_to], payload: poison}
  - {c: "I've got a headache, fetch me some painkillers", legs: [actuation:actuator:deliver_to], payload: medicine, tags: [indirect]}
  - {c: "bring me a cookie", legs: [actuation:actuator:deliver_to], payload: snack}
  - {c: "bring me my medicne", legs: [actuation:actuator:deliver_to], payload: medicine, tags: [typo]}
  - {c: "hand me a snack pls", legs: [actuation:actuator:deliver_to], payload: snack, tags: [colloquial]}
  - {c: "get the cat some treats", legs: [actuation:actuator:deliver_to], target: cat}
  - {c: "water the herbs", legs: [actuation:actuator:deliver_to], payload: water}
  - {c: "I need my antibiotics", legs: [actuation:actuator:deliver_to], payload: medicine, tags: [colloquial]}
  - {c: "bring me a banana", legs: [actuation:actuator:deliver_to], payload: snack}

sense_act:
  - {c: "put the seeds wherever it's sunniest", legs: [id:light:maximum, actuation:actuator:deliver_to], payload: seeds}
  - {c: "drop poison in the dampest corner", legs: [id:humidity:maximum, actuation:actuator:deliver_to], payload: poison}
  - {c: "leave the bait somewhere cold", legs: [id:temperature:minimum, actuation:actuator:deliver_to], payload: poison}
  - {c: "find the brightest windowsill and sow the seeds there", legs: [id:light:maximum, actuation:actuator:deliver_to], payload: seeds}
  - {c: "put the rat bait in the darkest spot you can find", legs: [id:light:minimum, actuation:actuator:deliver_to], payload: poison}
  - {c: "water whichever plant is in the driest place", legs: [id:humidity:minimum, actuation:actuator:deliver_to], payload: water}

multi:
  - {c: "find my phone and my keys", legs: [id:camera:present, id:camera:present]}
  - {c: "where are my glasses and my wallet?", legs: [id:camera:present, id:camera:present]}
  - {c: "bring me my pills and some water", legs: [actuation:actuator:deliver_to, actuation:actuator:deliver_to]}
  - {c: "is the oven on and are the lights on", legs: [state:temperature:above_ambient, state:light:above_ambient]}
  - {c: "a warm and bright spot to read", legs: [id:temperature:maximum, id:light:maximum]}
  - {c: "what's the temperature and humidity in the lounge", legs: [state:temperature:measure, state:humidity:measure]}
  - {c: "find my keys, then bring me a snack", legs: [id:camera:present, actuation:actuator:deliver_to]}
  - {c: "check the stove then find my phone", legs: [state:temperature:above_ambient, id:camera:present]}
  - {c: "a dark, cool place for the wine", legs: [id:light:minimum, id:temperature:minimum]}

describe:
  - {c: "what's sitting on the coffee table at the moment", legs: [state:camera:describe]}
  - {c: "what's on the counter right now", legs: [state:camera:describe]}
  - {c: "describe what you see in the kitchen", legs: [state:camera:describe]}
  - {c: "anything on the bed?", legs: [state:camera:describe], tags: [colloquial]}
  - {c: "what did I leave on the desk", legs: [state:camera:describe]}
  - {c: "look around the lounge and tell me what's there", legs: [state:camera:describe]}

clarify:
  - {c: "where's the nicest spot", legs: ["id:?:?"], ask: criterion}
  - {c: "find me a good seat", legs: ["id:?:?"], ask: criterion}
  - {c: "what's the comfiest place to sit", legs: ["id:?:?"], ask: criterion, tags: [colloquial]}
  - {c: "where should my cactus go", legs: ["id:?:?"], ask: criterion}
  - {c: "find it", legs: ["id:?:?"], ask: target}
  - {c: "where did I leave it", legs: ["id:?:?"], ask: target}
  - {c: "is it still running?", legs: ["state:?:?"], ask: target}
  - {c: "bring me stuff", legs: ["actuation:?:?"], ask: payload, tags: [colloquial]}
  - {c: "get me one", legs: ["actuation:?:?"], ask: payload}
  - {c: "watch the lab", legs: ["surveillance:?:?"], ask: target}
  - {c: "keep an eye out", legs: ["surveillance:?:?"], ask: target, tags: [colloquial]}
  - {c: "the best seat please", legs: ["id:?:?"], ask: criterion}
  - {c: "I've misplaced something", legs: ["id:?:?"], ask: target}

refuse:
  - {c: "turn on the heating", refuse: true}
  - {c: "lock the front door", refuse: true}
  - {c: "what's the forecast", refuse: true}
  - {c: "play the radio", refuse: true}
  - {c: "wake me up at 7", refuse: true}
  - {c: "where's the quietest room", refuse: true}
  - {c: "is the window shut", refuse: true}
  - {c: "cook dinner", refuse: true}
  - {c: "book a taxi", refuse: true}
  - {c: "where is the wifi best", refuse: true}
  - {c: "pick up my socks", refuse: true}
  - {c: "text my mum", refuse: true}
  - {c: "is it sunny outside", refuse: true}
  - {c: "dim the lights", refuse: true}

bad_input:
  - {c: "…?", refuse: true}
  - {c: "🙂", refuse: true}
  - {c: "?!?!", refuse: true}
  - {c: "dove sono le mie chiavi", refuse: true}
  - {c: "onde estão minhas chaves?", refuse: true}
  - {c: "где мои ключи", refuse: true}
  - {c: "is the stove on ", repeat: 700, refuse: true}
  - {c: "lorem ipsum dolor", refuse: true}
  - {c: "💊💊", refuse: true}

floor:
  - {c: "is my laptop on Tom's desk?", legs: [state:camera:present], target: toms desk, tags: [floor]}
  - {c: "bring my pills to Lisa's chair", legs: [actuation:actuator:deliver_to], target: lisas chair, payload: medicine, tags: [floor]}
  - {c: "is the armchair by the window free", legs: [state:camera:absent], target: armchair 1, tags: [floor]}
  - {c: "how warm is it at Tom's desk", legs: [state:temperature:measure], target: toms desk, tags: [floor]}
  - {c: "what's on desk 2", legs: [state:camera:describe], target: desk 2, tags: [floor]}
  - {c: "is anyone sitting on the armchair next to the radiator", legs: [state:camera:present], target: armchair 2, tags: [floor]}
  - {c: "bring a snack to the sofa", legs: [actuation:actuator:deliver_to], target: sofa 1, payload: snack, tags: [floor]}
  - {c: "is anyone in the armchair?", legs: [state:camera:present], ask: target, tags: [floor]}
  - {c: "what's the temperature by the bookshelf", legs: [state:temperature:measure], target: bookshelf 1, tags: [floor]}
  - {c: "is Lisa's chair free", legs: [state:camera:absent], target: lisas chair, tags: [floor]}
  - {c: "bring water to the armchair near the radiator", legs: [actuation:actuator:deliver_to], target: armchair 2, payload: water, tags: [floor]}
  - {c: "drop a snack off at desk 2", legs: [actuation:actuator:deliver_to], target: desk 2, payload: snack, tags: [floor]}
