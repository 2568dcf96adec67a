# Class -> the Japanese words people use for it (the room-type dictionary of Japanese homes, e.g. the
# SpCoTMHP 3LDK homes: map-session --aliases conf/session/aliases/ja.yaml). One file per language,
# never per home. The words align learned concepts with the generator's classes, and a region of a
# class where nothing was heard is named with its class's words (docs/method.md#room-type-dictionary).
# Where a class has several words (the kitchen class holds the kitchen and the dining area), the word
# heard in a region names it; the first word is the dictionary's answer where none was heard.
living_room: [リビング, 居間]
kitchen: [キッチン, ダイニング, 台所]
bedroom: [寝室, 子供部屋, 和室]
bathroom: [風呂, 浴室]
toilet: [トイレ]
washroom: [洗面所, 脱衣所]
closet: [物置き, 物置, 収納, クローゼット]
balcony: [ベランダ, バルコニー]
corridor: [廊下]
entrance: [玄関]
